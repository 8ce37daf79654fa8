// ControlServer: the control socket (REP). Each request gets exactly one reply, an error reply for
// anything malformed, so the socket never wedges and the daemon keeps serving. A request larger
// than max_request_bytes gets the too_large error; one beyond that by protocol::kHardRequestSlack
// makes ZeroMQ drop the connection unread, which bounds what a peer can make the daemon hold.
#pragma once

#include <string>
#include <vector>
#include <zmq.hpp>

#include "daemon/server/control_handler.h"

namespace gridscan::daemon {

class ControlServer {
 public:
  // Binds the endpoints (gridscan::Error naming one that fails).
  // `curve_secret_key`: socket_binding.h.
  ControlServer(zmq::context_t& context, const std::vector<std::string>& endpoints,
                std::size_t max_request_bytes, const std::string& curve_secret_key = "");

  // Serves requests through `handler` until `stop_fd` (a signalfd, an eventfd) is readable.
  void serve(const ControlHandler& handler, int stop_fd);

  const std::vector<std::string>& endpoints() const { return endpoints_; }

 private:
  zmq::socket_t socket_;
  std::vector<std::string> endpoints_;
};

}  // namespace gridscan::daemon
