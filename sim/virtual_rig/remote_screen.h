// RemoteScreen: the PatternScreen of a virtual rig in another process (gridscan-simcam), reached
// through its UDP control port (sim/virtual_rig/control_protocol.h). Each call waits for the
// reply, so a frame triggered after show() returns shows the new pattern.
#pragma once

#include <cstdint>
#include <string>

#include "sim/virtual_rig/control_protocol.h"
#include "sim/virtual_rig/pattern_screen.h"

namespace gridscan::sim {

class RemoteScreen final : public PatternScreen {
 public:
  // Retries of one request before the simcam counts as gone, and the wait for each reply.
  static constexpr int kTries = 3;
  static constexpr int kReplyTimeoutMs = 300;

  // `address` is an IPv4 address (gridscan::Error otherwise). Nothing is sent until the first call.
  RemoteScreen(const std::string& address, int port);
  ~RemoteScreen() override;
  RemoteScreen(const RemoteScreen&) = delete;
  RemoteScreen& operator=(const RemoteScreen&) = delete;

  void load(const PatternSequence& sequence) override;
  void show(std::optional<int> pattern, int view) override;
  // The simcam runs the schedule on its side and fires its camera from it; this returns once the
  // simcam has begun. A lost reply makes the resent request restart the run.
  void run(std::chrono::microseconds exposure, std::chrono::microseconds period, int view) override;
  // The simcam's status line: "pattern=<k|dark> view=<v> sequence=<text>".
  std::string status();

 private:
  control::Reply request(control::Request request);

  std::string where_;  // "simcam 127.0.0.1:3957", the start of every error
  int fd_ = -1;
  std::uint32_t next_seq_ = 1;
};

}  // namespace gridscan::sim
