// The stages of `gridscan process` after the patches are in and aligned, whichever source they
// came from (a folder, the live stream): overlap removal, the merge and the streamed PLY, a
// summary line each, then the total time and the peak memory.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/merge/overlap_removal.h"

namespace gridscan::cli {

struct MergeStageOptions {
  std::filesystem::path out;  // the merged mesh, binary PLY
  int threads = 0;
  float max_distance = OverlapOptions{}.max_distance;
};

inline double millions(std::size_t n) {
  return double(n) / 1e6;
}

// `patches` in view order: the line naming the views missing between the first and the last,
// when any are.
void reportMissingViews(const std::vector<DepthPatch>& patches);

// Overlap removal, merge and PLY of `patches` (their overlaps are masked and averaged in place);
// the total is timed from `start`, when the command began.
void mergeAndWrite(std::vector<DepthPatch>& patches, const MergeStageOptions& options,
                   std::chrono::steady_clock::time_point start);

}  // namespace gridscan::cli
