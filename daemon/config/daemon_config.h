// DaemonConfig: gridscand's configuration, read from TOML (docs/config.md documents every key). A
// file need only name the keys it changes; the rest take the embedded default, which is the
// simulated rig, so gridscand with no file runs and scans. Loading validates everything the text
// alone can tell: an unknown table or key, a wrong type or an out-of-range value is a
// gridscan::Error naming the file, the line and the key.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gridscan::daemon {

struct DevicesConfig {
  std::string camera;       // a driver URI (drivers/factory.h)
  std::string projector;    // a driver URI
  std::string stage;        // a driver URI, or empty: no stage, a scan is one view
  std::string calibration;  // a gridscan-rig JSON file; empty: the simulation's true rig model
};

// The in-process virtual rig that "sim" devices share.
struct SimulationConfig {
  std::string scene;  // sim::namedScene spec
  int sensor_width = 0;
  int sensor_height = 0;
};

struct ScanConfig {
  std::string pattern;  // PatternSequence text form
  int views = 1;        // of a scan that names none
  double exposure_us = 0;
  int frame_timeout_ms = 0;
  int decode_threads = 0;  // per decode; 0 = one per hardware thread
};

struct StoreConfig {
  std::filesystem::path directory;  // resolved: never empty
  std::uint64_t max_bytes = 0;
  std::uint64_t max_patches = 0;
  int zstd_level = 0;  // of each patch's channels
};

// ZeroMQ CURVE on the tcp:// endpoints: both files are read and checked at load.
struct CurveConfig {
  std::filesystem::path secret_key_file;  // empty: no CURVE
  std::string secret_key;                 // the server's, Z85 (40 characters)
  std::filesystem::path client_keys_file;
  std::vector<std::string> client_keys;  // the admitted clients' public keys, Z85
  bool enabled() const { return !secret_key.empty(); }
};

// How the stream sends a patch's channels (server.stream_encoding): raw, or zstd as the store
// keeps them. Auto is resolved at load (streamEncodingFor).
enum class StreamEncoding { Auto, Raw, Zstd };

// What auto means for these stream endpoints: raw when every one is ipc:// or loopback TCP, where
// the link outruns a client's zstd decompression; zstd when any reaches another interface.
StreamEncoding streamEncodingFor(const std::vector<std::string>& endpoints);

struct ServerConfig {
  std::vector<std::string> control;  // resolved endpoints, never empty
  std::vector<std::string> stream;
  StreamEncoding stream_encoding = StreamEncoding::Auto;  // resolved: never Auto
  std::filesystem::path runtime_directory;                // resolved: never empty
  std::uint64_t max_request_bytes = 0;
  CurveConfig curve;
};

struct DaemonConfig {
  std::string source;  // the file it came from, or "<embedded default>"
  DevicesConfig devices;
  SimulationConfig simulation;
  ScanConfig scan;
  StoreConfig store;
  ServerConfig server;
};

// Where a config can come from: the embedded default alone, a TOML file over it, or TOML text
// (named `source` in errors) over it. Directories and endpoints left empty are resolved from the
// environment (docs/config.md: $STATE_DIRECTORY, $RUNTIME_DIRECTORY, $XDG_*, $HOME).
DaemonConfig defaultConfig();
DaemonConfig loadConfig(const std::filesystem::path& path);
DaemonConfig parseConfig(std::string_view toml, std::string_view source);

// The embedded default, as TOML.
std::string_view defaultConfigText();

// The config as JSON text, for the protocol's `config` command.
std::string configJson(const DaemonConfig& config);

}  // namespace gridscan::daemon
