// The embedded default config: the simulated rig, one view a scan, loopback endpoints. It is TOML
// parsed like a file, so it is also the reference for every key (docs/config.md explains them).
#pragma once

#include <string_view>

namespace gridscan::daemon {

inline constexpr int kDefaultControlPort = 5560;
inline constexpr int kDefaultStreamPort = 5561;

inline constexpr std::string_view kDefaultConfigToml = R"toml(
[devices]
camera = "sim"
projector = "sim"
stage = "sim"
calibration = ""

[simulation]
scene = "part"
sensor = [1280, 1024]

[scan]
pattern = "het:steps=4;periods=20,22,24;gamma=2.2"
views = 1
exposure_us = 10000
frame_timeout_ms = 2000
decode_threads = 0

[store]
directory = ""
max_bytes = 1073741824
max_patches = 1000
zstd_level = 1

[server]
control = []
stream = []
stream_encoding = "auto"
runtime_directory = ""
max_request_bytes = 65536
curve_secret_key = ""
curve_client_keys = ""
)toml";

}  // namespace gridscan::daemon
