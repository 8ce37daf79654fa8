// ControlServer: the control port of a virtual rig served to other processes (gridscan-simcam),
// where a simulated projector says which pattern and view are current
// (sim/virtual_rig/control_protocol.h). It applies each request to the VirtualRig before it
// replies, so the sender's next trigger sees it.
#pragma once

#include <functional>
#include <string>

#include "sim/virtual_rig/virtual_rig.h"

namespace gridscan::sim {

class ControlServer {
 public:
  // Binds UDP `address`:`port`; throws gridscan::Error when it is taken. `rig` is borrowed and must
  // outlive the server. `verbose` logs every show request to stderr.
  // `on_load` runs after each sequence is loaded (gridscan-simcam flushes its trigger wire).
  ControlServer(const std::string& address, int port, VirtualRig& rig, bool verbose,
                std::function<void()> on_load = {});
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // For poll(): readable when a request waits.
  int fd() const { return fd_; }
  // Reads one waiting datagram, applies it and replies; bad requests get an error reply.
  void handleOne();

 private:
  std::string apply(const std::string& datagram);  // the reply's text; throws gridscan::Error

  VirtualRig& rig_;
  bool verbose_;
  std::function<void()> on_load_;
  int fd_ = -1;
};

}  // namespace gridscan::sim
