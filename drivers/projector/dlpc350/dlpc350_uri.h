// The argument of a DLPC350 projector URI:
//   dlpc350:[<bus>-<port>[.<port>...]][?<option>&...]
// Without a location, the first USB device 0451:6401; with one, the device at that bus and port
// path, as Linux names it in /sys/bus/usb/devices (1-1, 3-2.4). Options: image=<n> (the flash
// image that holds patterns 0..2, default 0), leds=red|green|yellow|blue|magenta|cyan|white (the
// LEDs lit, default white), timeout=<ms> (how long a command's transfer and answer may take,
// default 2000). docs/drivers.md, "The DLPC350 backend".
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/projector/dlpc350/dlpc350_commands.h"

namespace gridscan::drivers::dlpc350 {

struct Dlpc350Uri {
  // Empty: the first device. Otherwise the bus and the port path.
  int bus = 0;
  std::vector<std::uint8_t> ports;
  int first_image = 0;
  Leds leds = Leds::kWhite;
  std::chrono::milliseconds timeout{2000};
};

// Throws gridscan::Error starting with `id` for a malformed location, an unknown, repeated or
// malformed option, or a value out of range.
Dlpc350Uri parseDlpc350Uri(std::string_view argument, const std::string& id);

// "1-3.2"; "" for the first device.
std::string locationText(const Dlpc350Uri& uri);

}  // namespace gridscan::drivers::dlpc350
