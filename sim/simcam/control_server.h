// ControlServer: gridscan-simcam's control port, where a simulated projector in another process
// says which pattern and view are current (the protocol is drivers/sim/simcam_protocol.h). It
// applies each request to the SimRigState before it replies, so the sender's next trigger sees it.
#pragma once

#include <string>

#include "drivers/sim/sim_rig_state.h"

namespace gridscan::simcam {

class ControlServer {
 public:
  // Binds UDP `address`:`port`; throws gridscan::Error when it is taken. `state` is borrowed.
  ControlServer(const std::string& address, int port, drivers::SimRigState& state, bool verbose);
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  int fd() const { return fd_; }
  // Reads one waiting datagram, applies it and replies; bad requests get an error reply.
  void handleOne();

 private:
  std::string apply(const std::string& datagram);  // the reply's text; throws gridscan::Error

  drivers::SimRigState& state_;
  bool verbose_;
  int fd_ = -1;
};

}  // namespace gridscan::simcam
