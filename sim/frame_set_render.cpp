#include "sim/frame_set_render.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace gridscan::sim {

FrameSet renderFrameSet(const ViewRenderer& renderer, const PatternSequence& sequence,
                        std::uint64_t seed) {
  FrameSet set;
  set.sequence = sequence;
  set.bit_depth = renderer.rig().camera.bit_depth;
  set.frames.resize(std::size_t(sequence.count()));
  set.metadata.exposure_us = renderer.rig().camera.exposure_us;
  set.metadata.pattern = sequence.text();
  // Frame 0 on this thread first: a bad sequence throws here rather than in a worker. render() is
  // const and thread-safe; the other patterns are shared out one at a time.
  set.frames[0] = renderer.render(sequence, 0, seed);
  std::atomic<int> next{1};
  auto work = [&] {
    for (int k = next++; k < sequence.count(); k = next++)
      set.frames[std::size_t(k)] = renderer.render(sequence, k, seed + std::uint64_t(k));
  };
  std::vector<std::jthread> workers(std::max(1u, std::thread::hardware_concurrency()) - 1);
  for (auto& w : workers) w = std::jthread(work);
  work();
  workers.clear();
  return set;
}

}  // namespace gridscan::sim
