// The peer libraries of bench suite `merge`, each behind a plain-array interface in its own
// translation unit, so that Open3D and OpenCV headers never meet. Each times only the peer's own
// call, as the median of `reps` runs after a warm-up run, in milliseconds; conversion into the
// peer's types (and Open3D's target normals) happens before the clock starts. Poses are
// row-major 4x4 source_to_target matrices.
#pragma once

#include <array>
#include <vector>

#include "pipeline/core/camera_intrinsics.h"

namespace gridscan::bench {

using Matrix4 = std::array<double, 16>;

// Open3D RegistrationICP with TransformationEstimationPointToPlane of `source` onto `target`
// (3 floats a point, each in its camera frame), its default convergence criteria (30 iterations
// at most), correspondences up to `max_distance` mm, the target's normals estimated first
// (EstimateNormals, 30 nearest neighbours). OpenMP on `threads` threads (returned).
double open3dPointToPlane(const std::vector<float>& source, const std::vector<float>& target,
                          double max_distance, const Matrix4& init, int reps, Matrix4& result,
                          int& threads);

// OpenCV rgbd ICPOdometry between two depth maps (float mm, width x height row-major, NaN where
// none; given to it in metres, the unit of its defaults) of the camera's pinhole matrix (it has no
// distortion model), with all its defaults (pyramid, iterations, point fraction, depth limits).
// `converged` is what compute() returns. Also returns OpenCV's thread count.
double opencvIcpOdometry(const std::vector<float>& source_depth,
                         const std::vector<float>& target_depth, const CameraIntrinsics& camera,
                         const Matrix4& init, int reps, Matrix4& result, bool& converged,
                         int& threads);

}  // namespace gridscan::bench
