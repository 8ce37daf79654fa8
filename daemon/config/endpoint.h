// The endpoints gridscand may bind: loopback TCP ("tcp://127.0.0.1:5560", "tcp://[::1]:5560",
// "tcp://localhost:5560"; port "*" takes any free one) and ipc:// paths. Any other interface
// would need ZeroMQ CURVE keys, which this gridscand does not serve yet, so such an endpoint is
// refused rather than served in the clear.
#pragma once

#include <string>
#include <string_view>

namespace gridscan::daemon {

// Throws gridscan::Error, "<what>: '<endpoint>': <why>", for anything but the above.
void checkEndpoint(std::string_view endpoint, const std::string& what);

}  // namespace gridscan::daemon
