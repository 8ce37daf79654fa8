#include "daemon/config/curve_key_file.h"

#include <zmq.h>

#include <cstdint>
#include <sstream>

#include "pipeline/core/error.h"
#include "pipeline/io/file_io.h"

namespace gridscan::daemon {
namespace {

constexpr std::uint64_t kMaxKeyFileBytes = 1 << 20;
constexpr std::size_t kZ85KeyLength = 40;  // a 32-byte CURVE key in Z85

}  // namespace

std::vector<std::string> readCurveKeyFile(const std::filesystem::path& path) {
  const std::string text = readFile(path, kMaxKeyFileBytes, "a CURVE key file");
  std::vector<std::string> keys;
  std::istringstream lines(text);
  int number = 0;
  for (std::string line; std::getline(lines, line);) {
    ++number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string key = line.substr(first, line.find_last_not_of(" \t\r") + 1 - first);
    std::uint8_t decoded[32];
    if (key.size() != kZ85KeyLength || !zmq_z85_decode(decoded, key.c_str()))
      throw Error(path.string() + ":" + std::to_string(number) +
                  ": not a CURVE key (40 characters of Z85, as zmq_curve_keypair makes)");
    keys.push_back(key);
  }
  if (keys.empty()) throw Error(path.string() + ": holds no key");
  return keys;
}

std::string readOneCurveKey(const std::filesystem::path& path, std::string_view kind) {
  const std::vector<std::string> keys = readCurveKeyFile(path);
  if (keys.size() != 1)
    throw Error(path.string() + ": holds " + std::to_string(keys.size()) + " keys; " +
                std::string(kind) + " holds one");
  return keys.front();
}

}  // namespace gridscan::daemon
