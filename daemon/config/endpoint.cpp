#include "daemon/config/endpoint.h"

#include <charconv>

#include "pipeline/core/error.h"

namespace gridscan::daemon {
namespace {

bool isLoopbackHost(std::string_view host) {
  return host == "localhost" || host == "[::1]" ||
         (host.starts_with("127.") &&
          host.find_first_not_of("0123456789.") == std::string_view::npos);
}

}  // namespace

bool isLocalEndpoint(std::string_view endpoint) {
  if (endpoint.starts_with("ipc://")) return true;
  if (!endpoint.starts_with("tcp://")) return false;
  const std::string_view rest = endpoint.substr(6);
  return isLoopbackHost(rest.substr(0, rest.rfind(':')));
}

void checkEndpoint(std::string_view endpoint, const std::string& what, bool curve) {
  const std::string named = what + ": '" + std::string(endpoint) + "': ";
  if (endpoint.starts_with("ipc://")) {
    if (endpoint.size() == 6) throw Error(named + "an ipc:// endpoint needs a path");
    return;
  }
  if (!endpoint.starts_with("tcp://")) throw Error(named + "not a tcp:// or ipc:// endpoint");
  const std::string_view rest = endpoint.substr(6);
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos || colon + 1 == rest.size())
    throw Error(named + "needs a port (tcp://127.0.0.1:<port>, or * for any free one)");
  const std::string_view host = rest.substr(0, colon), port = rest.substr(colon + 1);
  if (port != "*") {
    int n = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), n);
    if (ec != std::errc() || end != port.data() + port.size() || n < 1 || n > 65535)
      throw Error(named + "'" + std::string(port) + "' is not a port (1..65535 or *)");
  }
  if (!isLoopbackHost(host) && !curve)
    throw Error(named + "'" + std::string(host) +
                "' is not a loopback address; serving another interface needs ZeroMQ CURVE keys: "
                "set server.curve_secret_key and server.curve_client_keys (docs/config.md), or "
                "use 127.0.0.1, [::1] or ipc://");
}

}  // namespace gridscan::daemon
