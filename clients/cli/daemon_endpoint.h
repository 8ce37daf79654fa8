// The control endpoint the daemon commands (status, scan, pull) talk to unless told otherwise:
// gridscand's default loopback TCP endpoint (docs/config.md).
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <string>

namespace gridscan::cli {

inline constexpr const char* kDefaultEndpoint = "tcp://127.0.0.1:5560";

struct DaemonOptions {
  std::string endpoint = kDefaultEndpoint;
  double timeout_s = 30;  // for each reply
};

// Adds --endpoint and --timeout to `command`, bound to `options`.
inline void addEndpointOptions(CLI::App* command, DaemonOptions& options) {
  command->add_option("--endpoint", options.endpoint, "gridscand's control endpoint")
      ->capture_default_str();
  command->add_option("--timeout", options.timeout_s, "Seconds to wait for each reply")
      ->check(CLI::Range(0.001, 3600.0))
      ->capture_default_str();
}

inline std::chrono::milliseconds replyTimeout(const DaemonOptions& options) {
  return std::chrono::milliseconds(std::int64_t(options.timeout_s * 1000));
}

}  // namespace gridscan::cli
