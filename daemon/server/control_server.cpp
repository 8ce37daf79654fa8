#include "daemon/server/control_server.h"

#include "daemon/server/protocol.h"
#include "daemon/server/socket_binding.h"

namespace gridscan::daemon {

ControlServer::ControlServer(zmq::context_t& context, const std::vector<std::string>& endpoints,
                             std::size_t max_request_bytes, const std::string& curve_secret_key)
    : socket_(context, zmq::socket_type::rep) {
  socket_.set(zmq::sockopt::maxmsgsize,
              std::int64_t(max_request_bytes + protocol::kHardRequestSlack));
  socket_.set(zmq::sockopt::linger, 0);
  endpoints_ = bindAll(socket_, endpoints, "control", curve_secret_key);
}

void ControlServer::serve(const ControlHandler& handler, int stop_fd) {
  for (;;) {
    zmq::pollitem_t items[] = {{socket_.handle(), 0, ZMQ_POLLIN, 0},
                               {nullptr, stop_fd, ZMQ_POLLIN, 0}};
    zmq::poll(items, 2, std::chrono::milliseconds(-1));
    if (items[1].revents & ZMQ_POLLIN) return;
    if (!(items[0].revents & ZMQ_POLLIN)) continue;
    const std::vector<std::string> request = receiveWaiting(socket_);
    if (request.empty()) continue;
    const Reply reply = handler.handle(request);
    socket_.send(zmq::buffer(reply.json),
                 reply.frames.empty() ? zmq::send_flags::none : zmq::send_flags::sndmore);
    for (std::size_t i = 0; i < reply.frames.size(); ++i)
      socket_.send(zmq::buffer(reply.frames[i]),
                   i + 1 < reply.frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
}

}  // namespace gridscan::daemon
