// When two neighbouring pixels of a patch lie on one surface: the rule that triangulation and
// normal estimation share (paper 4.1: "if the difference in the depth value is too large, the two
// points are considered as disconnected").
//
// Pixels p and q one step apart (along a row, a column or a diagonal), with depths d_p and d_q, are
// connected when both are valid (not NaN) and
//
//   |d_p - d_q| <= max_slope * s * max(d_p, d_q)
//
// where s is the angular size of the step: 1/fx along a row, 1/fy along a column and
// sqrt(1/fx^2 + 1/fy^2) along a diagonal. s * max(d_p, d_q) is the step's footprint on a surface
// facing the camera, and |d_p - d_q| / footprint is the tangent of the surface's tilt away from
// facing the camera. So the rule keeps surfaces tilted by less than atan(max_slope) (78.7 degrees
// for the default 5) and cuts steeper ones, which in a scan are almost always jumps at silhouettes
// and occlusions. An edge at angle a from the viewing ray has slope about 1 / tan(a), so the rule
// matches PCL OrganizedFastMesh's angle tolerance atan(1 / max_slope). The footprint ignores the
// lens distortion's change of pixel size across the image (a few percent for real lenses).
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

// True when depths a and b are connected under `factor` (a member of EdgeThresholds). False when
// either is NaN: every comparison with NaN is false, which is what lets the grid loops run without
// separate validity tests.
template <typename T>
inline bool connected(T a, T b, T factor) {
  return std::abs(a - b) <= factor * std::max(a, b);
}

}  // namespace gridscan
