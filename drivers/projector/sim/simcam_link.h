// SimcamLink: the SimScreen of a gridscan-simcam process, reached through its UDP control port
// (the protocol is in drivers/sim/simcam_protocol.h). Each call waits for the simcam's reply, so a
// frame triggered after show() returns shows the new pattern.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/sim/sim_screen.h"
#include "drivers/sim/simcam_protocol.h"

namespace gridscan::drivers {

class SimcamLink final : public SimScreen {
 public:
  // Retries of one request before the simcam counts as gone, and the wait for each reply.
  static constexpr int kTries = 3;
  static constexpr int kReplyTimeoutMs = 300;

  // `address` is an IPv4 address (gridscan::Error otherwise). Nothing is sent until the first call.
  SimcamLink(const std::string& address, int port);
  ~SimcamLink() override;
  SimcamLink(const SimcamLink&) = delete;
  SimcamLink& operator=(const SimcamLink&) = delete;

  void load(const PatternSequence& sequence) override;
  void show(std::optional<int> pattern, int view) override;
  // The simcam's status line: "pattern=<k|dark> view=<v> sequence=<text>".
  std::string status();

 private:
  simcam::Reply request(simcam::Request request);

  std::string where_;  // "simcam 127.0.0.1:3957", the start of every error
  int fd_ = -1;
  std::uint32_t next_seq_ = 1;
};

}  // namespace gridscan::drivers
