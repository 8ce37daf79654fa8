// A decoded depth grid against the simulator's truth: what `gridscan demo` and `gridscan sim
// check` print.
#pragma once

#include <cstddef>

#include "pipeline/core/grid.h"

namespace gridscan::cli {

struct DepthError {
  std::size_t both = 0;          // valid in the decode and the truth
  std::size_t decoded_only = 0;  // valid in the decode, not in the truth
  std::size_t truth_only = 0;    // valid in the truth, not decoded
  double rms_um = 0;             // over `both`
  double p99_um = 0;             // 99th percentile of |decoded - truth|
  double max_um = 0;
};

// `decoded` and `truth` are of one size; NaN is no point.
DepthError depthError(const Grid<float>& decoded, const Grid<float>& truth);

}  // namespace gridscan::cli
