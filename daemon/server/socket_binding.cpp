#include "daemon/server/socket_binding.h"

#include <filesystem>
#include <system_error>

#include "daemon/config/endpoint.h"
#include "pipeline/core/error.h"

namespace gridscan::daemon {

std::vector<std::string> receiveWaiting(zmq::socket_t& socket) {
  std::vector<std::string> frames;
  zmq::message_t frame;
  do {
    if (!socket.recv(frame, zmq::recv_flags::dontwait)) break;
    frames.emplace_back(frame.to_string());
  } while (frame.more());
  return frames;
}

std::vector<std::string> bindAll(zmq::socket_t& socket, const std::vector<std::string>& endpoints,
                                 std::string_view role, const std::string& curve_secret_key) {
  std::vector<std::string> bound;
  if (!curve_secret_key.empty() &&
      zmq_socket_monitor(socket.handle(), handshakeMonitor(role).c_str(),
                         ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) != 0)
    throw Error("the " + std::string(role) +
                " socket: cannot monitor its handshakes: " + zmq_strerror(zmq_errno()));
  for (const std::string& endpoint : endpoints) {
    const std::string what = "the " + std::string(role) + " socket";
    const bool curve = !curve_secret_key.empty() && endpoint.starts_with("tcp://");
    checkEndpoint(endpoint, what, curve);
    if (endpoint.starts_with("ipc://")) {
      const std::filesystem::path dir = std::filesystem::path(endpoint.substr(6)).parent_path();
      std::error_code ec;
      if (!dir.empty()) std::filesystem::create_directories(dir, ec);
      if (ec)
        throw Error(what + ": '" + endpoint + "': cannot create " + dir.string() + ": " +
                    ec.message());
    }
    // Only a daemon with CURVE keys touches the options: a libzmq without CURVE refuses them.
    // ZeroMQ refuses an empty ZAP domain, so the plain listeners keep it too and the
    // authenticator admits their NULL handshakes.
    if (!curve_secret_key.empty()) {
      socket.set(zmq::sockopt::curve_server, curve);
      if (curve) socket.set(zmq::sockopt::curve_secretkey, curve_secret_key);
      socket.set(zmq::sockopt::zap_domain, std::string(kZapDomain));
    }
    try {
      socket.bind(endpoint);
    } catch (const zmq::error_t& e) {
      throw Error(what + ": cannot bind '" + endpoint + "': " + e.what());
    }
    bound.push_back(socket.get(zmq::sockopt::last_endpoint));
  }
  return bound;
}

}  // namespace gridscan::daemon
