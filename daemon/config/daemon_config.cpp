#include "daemon/config/daemon_config.h"

#include <zmq.h>
#include <algorithm>
#include <cstdlib>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml.hpp>

#include "daemon/config/curve_key_file.h"
#include "daemon/config/default_config.h"
#include "daemon/config/endpoint.h"
#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::daemon {
namespace {

constexpr std::string_view kDefaultSource = "<embedded default>";
// Larger config files are refused before they are read.
constexpr std::uint64_t kMaxConfigBytes = 1 << 20;

std::string typeName(const toml::value& v) {
  switch (v.type()) {
    case toml::value_t::boolean:
      return "a boolean";
    case toml::value_t::integer:
      return "an integer";
    case toml::value_t::floating:
      return "a float";
    case toml::value_t::string:
      return "a string";
    case toml::value_t::array:
      return "an array";
    case toml::value_t::table:
      return "a table";
    default:
      return "a date or time";
  }
}

std::string where(const toml::value& v, std::string_view source) {
  return std::string(source) + ":" + std::to_string(v.location().line());
}

// One key of the schema: its table and name, and how its value is read into the config.
struct Key {
  std::string_view table;
  std::string_view name;
  // Reads `v` (named `what` = "file:line: table.key" in errors) into `config`.
  std::function<void(const toml::value& v, const std::string& what, DaemonConfig& config)> read;
};

[[noreturn]] void wrongType(const toml::value& v, const std::string& what, std::string_view want) {
  throw Error(what + ": must be " + std::string(want) + ", not " + typeName(v));
}

std::string readString(const toml::value& v, const std::string& what) {
  if (!v.is_string()) wrongType(v, what, "a string");
  return v.as_string().str;
}

std::int64_t readInteger(const toml::value& v, const std::string& what, std::int64_t lo,
                         std::int64_t hi) {
  if (!v.is_integer()) wrongType(v, what, "an integer");
  const std::int64_t n = v.as_integer();
  if (n < lo || n > hi)
    throw Error(what + ": " + std::to_string(n) + " is out of range (" + std::to_string(lo) + ".." +
                std::to_string(hi) + ")");
  return n;
}

double readNumber(const toml::value& v, const std::string& what, double lo, double hi) {
  double x = 0;
  if (v.is_integer())
    x = double(v.as_integer());
  else if (v.is_floating())
    x = v.as_floating();
  else
    wrongType(v, what, "a number");
  if (!(x >= lo && x <= hi)) {
    std::ostringstream s;
    s << what << ": " << x << " is out of range (" << lo << ".." << hi << ")";
    throw Error(s.str());
  }
  return x;
}

std::vector<std::string> readStrings(const toml::value& v, const std::string& what) {
  if (!v.is_array()) wrongType(v, what, "an array of strings");
  std::vector<std::string> out;
  for (const toml::value& item : v.as_array())
    out.push_back(readString(item, what + "[" + std::to_string(out.size()) + "]"));
  return out;
}

// The schema reads the CURVE keys before the endpoints, so `curve` already says whether this file
// configured them.
std::vector<std::string> readEndpoints(const toml::value& v, const std::string& what, bool curve) {
  std::vector<std::string> endpoints = readStrings(v, what);
  for (std::size_t i = 0; i < endpoints.size(); ++i)
    checkEndpoint(endpoints[i], what + "[" + std::to_string(i) + "]", curve);
  return endpoints;
}

// A key file's keys (readCurveKeyFile). `path_value` is the key's value, `what` names the key. An
// empty path: no file, no keys.
std::vector<std::string> readKeyFile(const toml::value& path_value, const std::string& what,
                                     std::filesystem::path& path) {
  path = readString(path_value, what);
  if (path.empty()) return {};
  if (!path.is_absolute()) throw Error(what + ": '" + path.string() + "' must be an absolute path");
  try {
    return readCurveKeyFile(path);
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
}

void readSecretKey(const toml::value& v, const std::string& what, CurveConfig& curve) {
  const std::vector<std::string> keys = readKeyFile(v, what, curve.secret_key_file);
  curve.secret_key.clear();
  if (keys.empty()) return;
  if (keys.size() != 1)
    throw Error(what + ": " + curve.secret_key_file.string() + ": holds " +
                std::to_string(keys.size()) + " keys; a secret key file holds one");
  if (!zmq_has("curve"))
    throw Error(what + ": this libzmq was built without CURVE, so it cannot serve it");
  curve.secret_key = keys.front();
}

constexpr std::int64_t kGiB = std::int64_t(1) << 30;

// In the enum's order, so that an encoding's name is at its index.
constexpr std::pair<StreamEncoding, std::string_view> kStreamEncodings[] = {
    {StreamEncoding::Auto, "auto"}, {StreamEncoding::Raw, "raw"}, {StreamEncoding::Zstd, "zstd"}};

StreamEncoding readStreamEncoding(const toml::value& v, const std::string& what) {
  const std::string name = readString(v, what);
  for (const auto& [encoding, spelled] : kStreamEncodings)
    if (name == spelled) return encoding;
  throw Error(what + ": '" + name + "' is not an encoding (auto, raw or zstd)");
}

std::string_view streamEncodingName(StreamEncoding encoding) {
  return kStreamEncodings[std::size_t(encoding)].second;
}

const std::vector<Key>& schema() {
  using C = DaemonConfig;
  using V = toml::value;
  using S = std::string;
  static const std::vector<Key> keys = {
      {"devices", "camera",
       [](const V& v, const S& w, C& c) { c.devices.camera = readString(v, w); }},
      {"devices", "projector",
       [](const V& v, const S& w, C& c) { c.devices.projector = readString(v, w); }},
      {"devices", "stage",
       [](const V& v, const S& w, C& c) { c.devices.stage = readString(v, w); }},
      {"devices", "calibration",
       [](const V& v, const S& w, C& c) { c.devices.calibration = readString(v, w); }},
      {"simulation", "scene",
       [](const V& v, const S& w, C& c) { c.simulation.scene = readString(v, w); }},
      {"simulation", "sensor",
       [](const V& v, const S& w, C& c) {
         if (!v.is_array() || v.as_array().size() != 2)
           throw Error(w + ": must be an array of two integers, [width, height]");
         c.simulation.sensor_width = int(readInteger(v.as_array()[0], w + "[0]", 16, 8192));
         c.simulation.sensor_height = int(readInteger(v.as_array()[1], w + "[1]", 16, 8192));
       }},
      {"scan", "pattern",
       [](const V& v, const S& w, C& c) {
         c.scan.pattern = readString(v, w);
         try {
           PatternSequence::parse(c.scan.pattern);
         } catch (const Error& e) {
           throw Error(w + ": " + e.what());
         }
       }},
      {"scan", "views",
       [](const V& v, const S& w, C& c) { c.scan.views = int(readInteger(v, w, 1, 360)); }},
      {"scan", "exposure_us",
       [](const V& v, const S& w, C& c) { c.scan.exposure_us = readNumber(v, w, 1, 10e6); }},
      {"scan", "frame_timeout_ms",
       [](const V& v, const S& w, C& c) {
         c.scan.frame_timeout_ms = int(readInteger(v, w, 1, 600000));
       }},
      {"scan", "decode_threads",
       [](const V& v, const S& w, C& c) {
         c.scan.decode_threads = int(readInteger(v, w, 0, 256));
       }},
      {"store", "directory",
       [](const V& v, const S& w, C& c) { c.store.directory = readString(v, w); }},
      {"store", "max_bytes",
       [](const V& v, const S& w, C& c) {
         c.store.max_bytes = std::uint64_t(readInteger(v, w, 1 << 20, 1024 * kGiB));
       }},
      {"store", "max_patches",
       [](const V& v, const S& w, C& c) {
         c.store.max_patches = std::uint64_t(readInteger(v, w, 1, 10000000));
       }},
      {"store", "zstd_level",
       [](const V& v, const S& w, C& c) { c.store.zstd_level = int(readInteger(v, w, 1, 19)); }},
      {"server", "curve_secret_key",
       [](const V& v, const S& w, C& c) { readSecretKey(v, w, c.server.curve); }},
      {"server", "curve_client_keys",
       [](const V& v, const S& w, C& c) {
         c.server.curve.client_keys = readKeyFile(v, w, c.server.curve.client_keys_file);
       }},
      {"server", "control",
       [](const V& v, const S& w, C& c) {
         c.server.control = readEndpoints(v, w, c.server.curve.enabled());
       }},
      {"server", "stream",
       [](const V& v, const S& w, C& c) {
         c.server.stream = readEndpoints(v, w, c.server.curve.enabled());
       }},
      {"server", "stream_encoding",
       [](const V& v, const S& w, C& c) { c.server.stream_encoding = readStreamEncoding(v, w); }},
      {"server", "runtime_directory",
       [](const V& v, const S& w, C& c) { c.server.runtime_directory = readString(v, w); }},
      {"server", "max_request_bytes",
       [](const V& v, const S& w, C& c) {
         c.server.max_request_bytes = std::uint64_t(readInteger(v, w, 1024, 16 << 20));
       }},
  };
  return keys;
}

std::string joined(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// Every table and key of `root` must be in the schema.
void checkKnown(const toml::value& root, std::string_view source) {
  std::vector<std::string_view> tables;
  for (const Key& k : schema())
    if (std::find(tables.begin(), tables.end(), k.table) == tables.end()) tables.push_back(k.table);
  // Sorted by line, so that the first unknown key in the file is the one named.
  std::vector<std::pair<std::uint32_t, std::string>> problems;
  for (const auto& [table, value] : root.as_table()) {
    if (std::find(tables.begin(), tables.end(), table) == tables.end()) {
      problems.emplace_back(
          value.location().line(),
          where(value, source) + ": unknown " +
              (value.is_table() ? "table [" + table + "]" : "top-level key '" + table + "'") +
              " (the tables are: " + joined(tables) + ")");
      continue;
    }
    if (!value.is_table()) {
      problems.emplace_back(
          value.location().line(),
          where(value, source) + ": " + table + ": must be a table, not " + typeName(value));
      continue;
    }
    std::vector<std::string_view> names;
    for (const Key& k : schema())
      if (k.table == table) names.push_back(k.name);
    for (const auto& [name, v] : value.as_table())
      if (std::find(names.begin(), names.end(), name) == names.end())
        problems.emplace_back(v.location().line(), where(v, source) + ": unknown key '" + table +
                                                       "." + name + "' (the [" + table +
                                                       "] keys are: " + joined(names) + ")");
  }
  if (problems.empty()) return;
  std::sort(problems.begin(), problems.end());
  throw Error(problems.front().second);
}

toml::value parseToml(std::string_view text, std::string_view source) {
  std::istringstream in{std::string(text)};
  try {
    return toml::parse(in, std::string(source));
  } catch (const toml::syntax_error& e) {
    // toml11's message spans several lines with a drawing of the spot; its first line says what.
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    if (what.starts_with("[error] ")) what.erase(0, 8);
    throw Error(std::string(source) + ":" + std::to_string(e.location().line()) +
                ": not valid TOML: " + what);
  }
}

// Reads every key `root` has into `config`.
void apply(const toml::value& root, std::string_view source, DaemonConfig& config) {
  checkKnown(root, source);
  for (const Key& k : schema()) {
    if (!root.contains(std::string(k.table))) continue;
    const toml::value& table = root.at(std::string(k.table));
    if (!table.contains(std::string(k.name))) continue;
    const toml::value& v = table.at(std::string(k.name));
    k.read(v, where(v, source) + ": " + std::string(k.table) + "." + std::string(k.name), config);
  }
  // Either CURVE key alone would serve nothing or admit nobody.
  const CurveConfig& curve = config.server.curve;
  if (curve.secret_key.empty() != curve.client_keys.empty()) {
    const char* set = curve.secret_key.empty() ? "curve_client_keys" : "curve_secret_key";
    const char* unset = curve.secret_key.empty() ? "curve_secret_key" : "curve_client_keys";
    throw Error(where(root.at("server").at(set), source) + ": server." + set + ": needs server." +
                unset + " as well (CURVE needs the server's secret key and the clients' keys)");
  }
}

std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

// systemd's StateDirectory= and RuntimeDirectory= may list several; the first is ours.
std::filesystem::path firstOf(const std::string& list) {
  return list.substr(0, list.find(':'));
}

void resolve(DaemonConfig& config) {
  if (config.store.directory.empty()) {
    if (!environment("STATE_DIRECTORY").empty())
      config.store.directory = firstOf(environment("STATE_DIRECTORY"));
    else if (!environment("XDG_STATE_HOME").empty())
      config.store.directory = std::filesystem::path(environment("XDG_STATE_HOME")) / "gridscand";
    else if (!environment("HOME").empty())
      config.store.directory =
          std::filesystem::path(environment("HOME")) / ".local/state/gridscand";
    else
      config.store.directory = "/var/lib/gridscand";
  }
  if (config.server.runtime_directory.empty()) {
    if (!environment("RUNTIME_DIRECTORY").empty())
      config.server.runtime_directory = firstOf(environment("RUNTIME_DIRECTORY"));
    else if (!environment("XDG_RUNTIME_DIR").empty())
      config.server.runtime_directory =
          std::filesystem::path(environment("XDG_RUNTIME_DIR")) / "gridscan";
    else
      config.server.runtime_directory = "/run/gridscan";
  }
  const std::string runtime = config.server.runtime_directory.string();
  if (config.server.control.empty())
    config.server.control = {"tcp://127.0.0.1:" + std::to_string(kDefaultControlPort),
                             "ipc://" + runtime + "/control"};
  if (config.server.stream.empty())
    config.server.stream = {"tcp://127.0.0.1:" + std::to_string(kDefaultStreamPort),
                            "ipc://" + runtime + "/stream"};
  if (config.server.stream_encoding == StreamEncoding::Auto)
    config.server.stream_encoding = streamEncodingFor(config.server.stream);
}

DaemonConfig fromText(std::string_view text, std::string_view source) {
  DaemonConfig config;
  apply(parseToml(defaultConfigText(), kDefaultSource), kDefaultSource, config);
  if (source != kDefaultSource) apply(parseToml(text, source), source, config);
  config.source = std::string(source);
  resolve(config);
  return config;
}

}  // namespace

StreamEncoding streamEncodingFor(const std::vector<std::string>& endpoints) {
  const bool local = std::all_of(endpoints.begin(), endpoints.end(),
                                 [](const std::string& e) { return isLocalEndpoint(e); });
  return local ? StreamEncoding::Raw : StreamEncoding::Zstd;
}

std::string_view defaultConfigText() {
  return kDefaultConfigToml;
}

DaemonConfig defaultConfig() {
  return fromText(defaultConfigText(), kDefaultSource);
}

DaemonConfig parseConfig(std::string_view toml, std::string_view source) {
  return fromText(toml, source);
}

DaemonConfig loadConfig(const std::filesystem::path& path) {
  return fromText(readFile(path, kMaxConfigBytes, "a config file"), path.string());
}

std::string configJson(const DaemonConfig& c) {
  const nlohmann::json j = {
      {"source", c.source},
      {"devices",
       {{"camera", c.devices.camera},
        {"projector", c.devices.projector},
        {"stage", c.devices.stage},
        {"calibration", c.devices.calibration}}},
      {"simulation",
       {{"scene", c.simulation.scene},
        {"sensor", {c.simulation.sensor_width, c.simulation.sensor_height}}}},
      {"scan",
       {{"pattern", c.scan.pattern},
        {"views", c.scan.views},
        {"exposure_us", c.scan.exposure_us},
        {"frame_timeout_ms", c.scan.frame_timeout_ms},
        {"decode_threads", c.scan.decode_threads}}},
      {"store",
       {{"directory", c.store.directory.string()},
        {"max_bytes", c.store.max_bytes},
        {"max_patches", c.store.max_patches},
        {"zstd_level", c.store.zstd_level}}},
      {"server",
       {{"control", c.server.control},
        {"stream", c.server.stream},
        {"stream_encoding", streamEncodingName(c.server.stream_encoding)},
        {"runtime_directory", c.server.runtime_directory.string()},
        {"max_request_bytes", c.server.max_request_bytes},
        {"curve_secret_key", c.server.curve.secret_key_file.string()},
        {"curve_client_keys", c.server.curve.client_keys_file.string()}}},
  };
  return j.dump();
}

}  // namespace gridscan::daemon
