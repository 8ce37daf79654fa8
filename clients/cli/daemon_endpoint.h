// The control endpoint the daemon commands (status, scan, pull) talk to unless told otherwise:
// gridscand's default loopback TCP endpoint (docs/config.md), and the CURVE key files for a
// daemon that serves CURVE.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "clients/client/client.h"
#include "pipeline/core/error.h"

namespace gridscan::cli {

inline constexpr const char* kDefaultEndpoint = "tcp://127.0.0.1:5560";

struct DaemonOptions {
  std::string endpoint = kDefaultEndpoint;
  double timeout_s = 30;             // for each reply
  std::filesystem::path server_key;  // the daemon's CURVE public key file; empty: no CURVE
  std::filesystem::path client_key;  // this client's CURVE secret key file
};

// Adds --timeout, --server-key and --client-key to `command`, bound to `options`: for a command
// that names the endpoint otherwise (process --from).
inline void addConnectionOptions(CLI::App* command, DaemonOptions& options) {
  command->add_option("--timeout", options.timeout_s, "Seconds to wait for each reply")
      ->check(CLI::Range(0.001, 3600.0))
      ->capture_default_str();
  command->add_option("--server-key", options.server_key,
                      "CURVE: a file holding the daemon's public key (for a tcp:// endpoint of a "
                      "daemon with server.curve_secret_key)");
  command->add_option("--client-key", options.client_key,
                      "CURVE: a file holding this client's secret key, its public key listed in "
                      "the daemon's server.curve_client_keys");
}

// Adds --endpoint and the connection options to `command`, bound to `options`.
inline void addEndpointOptions(CLI::App* command, DaemonOptions& options) {
  command->add_option("--endpoint", options.endpoint, "gridscand's control endpoint")
      ->capture_default_str();
  addConnectionOptions(command, options);
}

inline std::chrono::milliseconds replyTimeout(const DaemonOptions& options) {
  return std::chrono::milliseconds(std::int64_t(options.timeout_s * 1000));
}

// The CURVE keys the options name, or none; both files or neither.
inline std::optional<client::CurveKeys> curveKeys(const DaemonOptions& options) {
  if (options.server_key.empty() && options.client_key.empty()) return std::nullopt;
  if (options.server_key.empty() || options.client_key.empty())
    throw Error(std::string(options.server_key.empty() ? "--client-key" : "--server-key") +
                " needs " + (options.server_key.empty() ? "--server-key" : "--client-key") +
                " too: CURVE takes the daemon's public key and this client's secret key");
  return client::loadCurveKeys(options.server_key, options.client_key);
}

// A client of the daemon the options name.
inline client::Client connectTo(const DaemonOptions& options) {
  return client::Client(options.endpoint, replyTimeout(options), curveKeys(options));
}

}  // namespace gridscan::cli
