// The control endpoint the daemon commands (status, scan, pull) talk to unless told otherwise:
// gridscand's default loopback TCP endpoint (docs/config.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace gridscan::cli {

inline constexpr const char* kDefaultEndpoint = "tcp://127.0.0.1:5560";

// Adds --endpoint to `command`, bound to `endpoint`.
inline void addEndpointOption(CLI::App* command, std::string& endpoint) {
  endpoint = kDefaultEndpoint;
  command->add_option("--endpoint", endpoint, "gridscand's control endpoint")
      ->capture_default_str();
}

}  // namespace gridscan::cli
