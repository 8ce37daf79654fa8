// CurveAuthenticator: gridscand's ZAP handler (ZeroMQ RFC 27), bound to inproc://zeromq.zap.01 in
// the daemon's context. ZeroMQ asks it about every CURVE handshake on the sockets that serve
// CURVE (socket_binding.h); it admits a client whose public key is on the configured list and
// refuses every other one, which then gets no reply at all. A client that does not speak CURVE
// fails the handshake before ZAP; the sockets' handshake monitors report those. Each refusal is
// counted and logged on standard error (at most a line a second of each kind, with the count so
// far). It must exist before the sockets bind.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

namespace gridscan::daemon {

class CurveAuthenticator {
 public:
  // `client_keys`: the admitted public keys, Z85; `roles`: the sockets whose handshake monitors
  // it reads (socket_binding.h).
  CurveAuthenticator(zmq::context_t& context, const std::vector<std::string>& client_keys,
                     const std::vector<std::string>& roles);
  ~CurveAuthenticator();
  CurveAuthenticator(const CurveAuthenticator&) = delete;
  CurveAuthenticator& operator=(const CurveAuthenticator&) = delete;

 private:
  void serve();
  // The ZAP reply's frames for one request's frames.
  std::vector<std::string> answer(const std::vector<std::string>& request);
  // One handshake monitor event's frames.
  void countFailedHandshake(const std::vector<std::string>& event);
  // Logs `line` unless a line of `kind` was logged within the last second.
  void log(int kind, const std::string& line);

  zmq::socket_t socket_;
  std::vector<zmq::socket_t> monitors_;
  std::chrono::steady_clock::time_point logged_[2];
  std::vector<std::string> keys_;  // binary, 32 bytes each
  int stop_fd_ = -1;
  // Refusals so far, by key (not listed) and before ZAP (a client without CURVE), for the log.
  std::uint64_t rejected_ = 0;
  std::uint64_t not_curve_ = 0;
  std::thread thread_;
};

}  // namespace gridscan::daemon
