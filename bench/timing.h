// Timing for the bench suites: medians of several runs after one warm-up run (which takes the
// first-touch page faults and fills the caches, as in a pipeline that processes patch after patch).
#pragma once

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace gridscan::bench {

inline double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

inline double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

template <typename Run>
double medianMs(int reps, Run&& run) {
  run();
  std::vector<double> ms;
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    ms.push_back(elapsedMs(start));
  }
  return median(ms);
}

// CPU time of the calling thread: what a run costs on a machine whose cores are shared, where the
// wall clock also counts the time other processes hold the core.
inline double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

struct Timing {
  double wall_ms = 0;  // median wall-clock time
  double cpu_ms = 0;   // median CPU time of the calling thread (all of it for a 1-thread run)
};

// Runs that take turns, round after round, so that a slow spell of a shared machine falls on all
// of them alike; each gets the median of its rounds (the first round is the warm-up).
inline std::vector<Timing> interleaved(int rounds, const std::vector<std::function<void()>>& runs) {
  std::vector<std::vector<double>> wall(runs.size()), cpu(runs.size());
  for (int round = 0; round <= rounds; ++round)
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const double cpu0 = threadCpuMs();
      const auto start = std::chrono::steady_clock::now();
      runs[k]();
      const double ms = elapsedMs(start);
      if (round == 0) continue;
      wall[k].push_back(ms);
      cpu[k].push_back(threadCpuMs() - cpu0);
    }
  std::vector<Timing> out;
  for (std::size_t k = 0; k < runs.size(); ++k) out.push_back({median(wall[k]), median(cpu[k])});
  return out;
}

// How much a second thread adds on this machine: the speed-up of two threads each spinning as long
// as one does alone (2 on two free cores; less when the cores are shared, as in a busy VM).
inline double twoThreadSpeedup() {
  auto spin = [] {
    volatile std::uint64_t x = 0;
    for (int i = 0; i < 100'000'000; ++i) x = x + 1;
  };
  const double one = medianMs(3, spin);
  const double two = medianMs(3, [&] {
    std::jthread other(spin);
    spin();
  });
  return 2 * one / two;
}

}  // namespace gridscan::bench
