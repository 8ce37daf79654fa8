// Binding a ZeroMQ socket to the configured endpoints: the directory of an ipc:// path is created,
// a failure names the endpoint and the socket's role, and the endpoints actually bound are
// returned (a port of * resolved).
#pragma once

#include <string>
#include <string_view>
#include <vector>
#include <zmq.hpp>

namespace gridscan::daemon {

std::vector<std::string> bindAll(zmq::socket_t& socket, const std::vector<std::string>& endpoints,
                                 std::string_view role);

}  // namespace gridscan::daemon
