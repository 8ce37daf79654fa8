// The shortest text that reads back as the same double ("2", "0.8", "1e+09"), for error messages.
#pragma once

#include <charconv>
#include <string>

namespace gridscan {

inline std::string formatNumber(double value) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

}  // namespace gridscan
