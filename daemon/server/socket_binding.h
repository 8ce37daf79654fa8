// Binding a ZeroMQ socket to the configured endpoints: the directory of an ipc:// path is created,
// a failure names the endpoint and the socket's role, and the endpoints actually bound are
// returned (a port of * resolved). With a CURVE secret key, every tcp:// endpoint serves CURVE
// (ZMQ_CURVE_SERVER, ZAP domain kZapDomain: the daemon's CurveAuthenticator admits each client
// and counts the failed handshakes reported to handshakeMonitor(role)); ipc:// endpoints stay
// plain, guarded by the file system's permissions. ZeroMQ copies a socket's options into each
// listener at bind, which is what lets one socket serve both.
#pragma once

#include <string>
#include <string_view>
#include <vector>
#include <zmq.hpp>

namespace gridscan::daemon {

inline constexpr std::string_view kZapDomain = "gridscand";

// Where a CURVE-serving socket of `role` ("control", "stream") reports its failed handshakes (a
// ZeroMQ socket monitor), for the CurveAuthenticator to count: a client that does not speak
// CURVE never reaches the ZAP handler.
inline std::string handshakeMonitor(std::string_view role) {
  return "inproc://gridscand-handshakes-" + std::string(role);
}

// The frames of the message waiting on `socket` (empty if none is).
std::vector<std::string> receiveWaiting(zmq::socket_t& socket);

// `curve_secret_key`: the server's Z85 secret key, or empty for no CURVE.
std::vector<std::string> bindAll(zmq::socket_t& socket, const std::vector<std::string>& endpoints,
                                 std::string_view role, const std::string& curve_secret_key);

}  // namespace gridscan::daemon
