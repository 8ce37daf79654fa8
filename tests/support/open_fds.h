// Counting the process's open file descriptors, to show that a device's every socket and file is
// released: the count after a camera is destroyed (or failed to open) must equal the count before.
#pragma once

#include <filesystem>

namespace gridscan::testing {

// Entries of /proc/self/fd (the directory's own descriptor included, the same each time).
inline int openFdCount() {
  int n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
    ++n;
  return n;
}

}  // namespace gridscan::testing
