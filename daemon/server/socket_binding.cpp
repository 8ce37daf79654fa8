#include "daemon/server/socket_binding.h"

#include <filesystem>
#include <system_error>

#include "daemon/config/endpoint.h"
#include "pipeline/core/error.h"

namespace gridscan::daemon {

std::vector<std::string> bindAll(zmq::socket_t& socket, const std::vector<std::string>& endpoints,
                                 std::string_view role) {
  std::vector<std::string> bound;
  for (const std::string& endpoint : endpoints) {
    const std::string what = "the " + std::string(role) + " socket";
    checkEndpoint(endpoint, what);
    if (endpoint.starts_with("ipc://")) {
      const std::filesystem::path dir = std::filesystem::path(endpoint.substr(6)).parent_path();
      std::error_code ec;
      if (!dir.empty()) std::filesystem::create_directories(dir, ec);
      if (ec)
        throw Error(what + ": '" + endpoint + "': cannot create " + dir.string() + ": " +
                    ec.message());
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
