#include "daemon/server/curve_authenticator.h"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "daemon/server/socket_binding.h"
#include "pipeline/core/error.h"

namespace gridscan::daemon {
namespace {

constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";
constexpr std::size_t kKeyBytes = 32;

std::string z85(const std::string& key) {
  char text[41] = {};
  zmq_z85_encode(text, reinterpret_cast<const std::uint8_t*>(key.data()), key.size());
  return text;
}

}  // namespace

CurveAuthenticator::CurveAuthenticator(zmq::context_t& context,
                                       const std::vector<std::string>& client_keys,
                                       const std::vector<std::string>& roles)
    : socket_(context, zmq::socket_type::rep) {
  for (const std::string& key : client_keys) {
    std::string binary(kKeyBytes, '\0');
    if (key.size() != 40 ||
        !zmq_z85_decode(reinterpret_cast<std::uint8_t*>(binary.data()), key.c_str()))
      throw Error("a CURVE client key: '" + key + "' is not 40 characters of Z85");
    keys_.push_back(std::move(binary));
  }
  socket_.set(zmq::sockopt::linger, 0);
  try {
    socket_.bind(kZapEndpoint);
  } catch (const zmq::error_t& e) {
    throw Error(std::string("the CURVE authenticator: cannot bind ") + kZapEndpoint + ": " +
                e.what());
  }
  // inproc:// may connect before the monitor binds, so these exist before the sockets do.
  for (const std::string& role : roles) {
    monitors_.emplace_back(context, zmq::socket_type::pair);
    monitors_.back().set(zmq::sockopt::linger, 0);
    monitors_.back().connect(handshakeMonitor(role));
  }
  stop_fd_ = ::eventfd(0, EFD_CLOEXEC);
  if (stop_fd_ < 0) throw Error("the CURVE authenticator: cannot make an eventfd");
  thread_ = std::thread([this] { serve(); });
}

CurveAuthenticator::~CurveAuthenticator() {
  const std::uint64_t one = 1;
  if (::write(stop_fd_, &one, sizeof one) != sizeof one) std::abort();
  thread_.join();
  ::close(stop_fd_);
}

void CurveAuthenticator::serve() {
  for (;;) {
    std::vector<zmq::pollitem_t> items = {{nullptr, stop_fd_, ZMQ_POLLIN, 0},
                                          {socket_.handle(), 0, ZMQ_POLLIN, 0}};
    for (zmq::socket_t& monitor : monitors_) items.push_back({monitor.handle(), 0, ZMQ_POLLIN, 0});
    zmq::poll(items.data(), items.size(), std::chrono::milliseconds(-1));
    if (items[0].revents & ZMQ_POLLIN) return;
    if (items[1].revents & ZMQ_POLLIN) {
      const std::vector<std::string> request = receiveWaiting(socket_);
      if (request.empty()) continue;
      const std::vector<std::string> reply = answer(request);
      for (std::size_t i = 0; i < reply.size(); ++i)
        socket_.send(zmq::buffer(reply[i]),
                     i + 1 < reply.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    }
    for (std::size_t m = 0; m < monitors_.size(); ++m)
      if (items[2 + m].revents & ZMQ_POLLIN) countFailedHandshake(receiveWaiting(monitors_[m]));
  }
}

void CurveAuthenticator::countFailedHandshake(const std::vector<std::string>& event) {
  // A monitor event: [2-byte event id, 4-byte value (the ZMTP error)], then the endpoint.
  if (event.size() != 2 || event[0].size() != 6) return;
  std::uint16_t id = 0;
  std::memcpy(&id, event[0].data(), sizeof id);
  if (id != ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL) return;
  const std::uint64_t n = ++not_curve_;
  log(1, "gridscand: curve: refused a client on " + event[1] +
             " whose handshake was not CURVE's (" + std::to_string(n) + " so far)");
}

void CurveAuthenticator::log(int kind, const std::string& line) {
  const auto now = std::chrono::steady_clock::now();
  if (logged_[kind] != std::chrono::steady_clock::time_point{} &&
      now - logged_[kind] < std::chrono::seconds(1))
    return;
  logged_[kind] = now;
  std::fprintf(stderr, "%s\n", line.c_str());
}

std::vector<std::string> CurveAuthenticator::answer(const std::vector<std::string>& request) {
  // RFC 27: version, request id, domain, address, routing id, mechanism, credentials.
  const std::string id = request.size() > 1 ? request[1] : "";
  if (request.size() < 6 || request[0] != "1.0")
    return {"1.0", id, "500", "not a ZAP 1.0 request", "", ""};
  const std::string& address = request[3];
  const std::string& mechanism = request[5];
  // A plain client never reaches a CURVE listener's ZAP (the mechanisms differ), so a NULL
  // handshake is one on a plain (ipc://) listener, and is let be.
  if (mechanism == "NULL") return {"1.0", id, "200", "OK", "", ""};
  const bool curve = mechanism == "CURVE" && request.size() == 7 && request[6].size() == kKeyBytes;
  if (curve && std::find(keys_.begin(), keys_.end(), request[6]) != keys_.end())
    return {"1.0", id, "200", "OK", z85(request[6]), ""};
  const std::uint64_t n = ++rejected_;
  const std::string who = curve ? "client key " + z85(request[6]) : "mechanism " + mechanism;
  log(0, "gridscand: curve: refused " + who + " from " + address +
             " (not in server.curve_client_keys; " + std::to_string(n) + " so far)");
  return {"1.0", id, "400", curve ? "unknown client key" : "CURVE only", "", ""};
}

}  // namespace gridscan::daemon
