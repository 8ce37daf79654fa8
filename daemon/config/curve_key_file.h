// CURVE key files, as gridscand's config names them (docs/config.md) and its clients read them:
// one key a line, 40 characters of Z85 as zmq_curve_keypair makes; blank lines and lines starting
// with # are skipped.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gridscan::daemon {

// The keys of the file; gridscan::Error naming the file (and the line) when it cannot be read, a
// line is not a key, or it holds none.
std::vector<std::string> readCurveKeyFile(const std::filesystem::path& path);

// The key of a file that holds one (`kind` names it: "a secret key file"); also an Error when it
// holds more.
std::string readOneCurveKey(const std::filesystem::path& path, std::string_view kind);

}  // namespace gridscan::daemon
