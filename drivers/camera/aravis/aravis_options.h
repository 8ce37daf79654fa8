// The Aravis backend's URI argument: "<device-id>[?<option>=<value>[&...]]". The options are read
// when the camera opens (docs/drivers.md lists them):
//
//   packet-size=<bytes>|auto      GigE Vision stream packet size; default: the device's, adjusted
//                                 by Aravis at the first stream if its test packet fails
//   socket-buffer=auto|fixed:<bytes>
//                                 the stream's receive socket buffer; auto (default) sizes it to a
//                                 frame
//   packet-resend=always|never    ask the device to resend missing packets (default always)
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace gridscan::drivers::aravis {

struct AravisOptions {
  std::string device_id;  // as arv_camera_new takes it; empty: the first device found
  // Unset: the device's own packet size; 0: Aravis finds the largest that passes.
  std::optional<int> packet_size;
  static constexpr int kAutoPacketSize = 0;
  // Unset: Aravis's auto socket buffer (one frame); else a fixed size in bytes.
  std::optional<int> socket_buffer_bytes;
  bool packet_resend = true;
};

// Parses `argument` (the URI after "aravis:"); throws gridscan::Error naming `uri` and the option
// for an unknown option, a repeated one, or a bad value.
AravisOptions parseAravisOptions(std::string_view uri, std::string_view argument);

}  // namespace gridscan::drivers::aravis
