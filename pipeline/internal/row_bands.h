// Splitting a grid's rows over threads (internal to pipeline/: geometry and decode use it).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace gridscan::detail {

// How many bands forRowBands makes of `rows` for `threads` (0 = one per hardware thread).
inline int bandCount(int rows, int threads) {
  if (threads == 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, std::min(threads, rows));
}

// The first row of band `band` of `bands`.
inline int bandBegin(int rows, int bands, int band) {
  return int(std::int64_t(rows) * band / bands);
}

// Runs body(v_begin, v_end) over `rows` split into `threads` contiguous bands (0 = one per hardware
// thread), the last band on the calling thread; returns when all are done. `body` must not throw.
template <typename Body>
void forRowBands(int rows, int threads, const Body& body) {
  const int bands = bandCount(rows, threads);
  std::vector<std::jthread> workers;
  for (int i = 0; i + 1 < bands; ++i)
    workers.emplace_back(body, bandBegin(rows, bands, i), bandBegin(rows, bands, i + 1));
  body(bandBegin(rows, bands, bands - 1), rows);
}

// Runs body(take) on `threads` threads (0 = one per hardware thread), the last on the calling
// thread, for work whose cost varies across the rows: take(v_begin, v_end) hands the caller the
// next `chunk` rows of `rows`, and returns false when none are left, so a thread that finishes
// early takes more. Returns when all are done. `body` must not throw.
template <typename Body>
void forRowChunks(int rows, int threads, int chunk, const Body& body) {
  std::atomic<int> next{0};
  const auto take = [&](int& v_begin, int& v_end) {
    v_begin = next.fetch_add(chunk, std::memory_order_relaxed);
    v_end = std::min(v_begin + chunk, rows);
    return v_begin < rows;
  };
  const int workers_count = bandCount(rows, threads);
  std::vector<std::jthread> workers;
  for (int i = 0; i + 1 < workers_count; ++i) workers.emplace_back([&] { body(take); });
  body(take);
}

}  // namespace gridscan::detail
