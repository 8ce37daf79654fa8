// When two neighbouring pixels of a patch lie on one surface: the rule that triangulation and
// normal estimation share (paper 4.1). Pixels p and q one step apart (along a row, a column or a
// diagonal), with depths d_p and d_q, are connected when both are valid (not NaN) and
//
//   |d_p - d_q| <= max_slope * s * max(d_p, d_q)
//
// where s is the angular size of the step: 1/fx along a row, 1/fy along a column and
// sqrt(1/fx^2 + 1/fy^2) along a diagonal. The rule keeps surfaces tilted by less than
// atan(max_slope) from facing the camera and cuts steeper ones (docs/grid-algorithms.md).
#pragma once

#include <algorithm>
#include <cmath>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/error.h"

namespace gridscan {

struct ConnectivityOptions {
  // Steepest kept slope, depth change per footprint; must be positive.
  float max_slope = 5.0f;
};

// The rule's factor max_slope * s per step direction, for one camera.
struct EdgeThresholds {
  float row = 0, column = 0, diagonal = 0;

  EdgeThresholds() = default;
  // Throws gridscan::Error when max_slope is not a positive number.
  EdgeThresholds(const CameraIntrinsics& camera, const ConnectivityOptions& options)
      : row(float(options.max_slope / camera.fx)),
        column(float(options.max_slope / camera.fy)),
        diagonal(float(options.max_slope *
                       std::sqrt(1 / (camera.fx * camera.fx) + 1 / (camera.fy * camera.fy)))) {
    if (!(options.max_slope > 0)) throw Error("connectivity: max_slope must be a positive number");
  }
};

// True when depths a and b are connected under `factor` (a member of EdgeThresholds); false when
// either is NaN, so the grid loops need no separate validity tests.
template <typename T>
inline bool connected(T a, T b, T factor) {
  return std::abs(a - b) <= factor * std::max(a, b);
}

}  // namespace gridscan
