// The memory of the calling process, for the merge methods that bench suite `merge` runs each in
// a process of its own: what is resident now, and the most that has been (the kernel's high-water
// mark, which no later free lowers).
#pragma once

#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <stdexcept>

namespace gridscan::bench {

inline long currentRssKb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) throw std::runtime_error("cannot read /proc/self/statm");
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

inline long peakRssKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

}  // namespace gridscan::bench
