// Splitting a grid's rows over threads (internal to pipeline/geometry).
#pragma once

#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

namespace gridscan::detail {

// Runs body(v_begin, v_end) over `rows` split into `threads` contiguous bands (0 = one per hardware
// thread), the last band on the calling thread; returns when all are done. `body` must not throw.
template <typename Body>
void forRowBands(int rows, int threads, const Body& body) {
  if (threads == 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, rows));
  std::vector<std::jthread> workers;
  for (int i = 0; i + 1 < threads; ++i)
    workers.emplace_back(body, int(std::int64_t(rows) * i / threads),
                         int(std::int64_t(rows) * (i + 1) / threads));
  body(int(std::int64_t(rows) * (threads - 1) / threads), rows);
}

}  // namespace gridscan::detail
