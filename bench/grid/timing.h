// Timing for bench suite `grid`: the median of several runs after one warm-up run (which takes the
// first-touch page faults and fills the caches, as in a pipeline that processes patch after patch).
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace gridscan::bench {

template <typename Run>
double medianMs(int reps, Run&& run) {
  run();
  std::vector<double> ms;
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count());
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

}  // namespace gridscan::bench
