// The endpoints gridscand may bind: loopback TCP ("tcp://127.0.0.1:5560", "tcp://[::1]:5560",
// "tcp://localhost:5560"; port "*" takes any free one) and ipc:// paths, and, only when CURVE keys
// are configured, TCP on any other interface: nothing is served in the clear beyond this host.
#pragma once

#include <string>
#include <string_view>

namespace gridscan::daemon {

// True for ipc:// and for tcp:// on a loopback host, of an endpoint that checkEndpoint accepted.
bool isLocalEndpoint(std::string_view endpoint);

// Throws gridscan::Error, "<what>: '<endpoint>': <why>", for anything but the above.
void checkEndpoint(std::string_view endpoint, const std::string& what, bool curve);

}  // namespace gridscan::daemon
