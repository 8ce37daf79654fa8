// The peer libraries of bench suite `merge`, each behind a plain-array interface in its own
// translation unit, so that Open3D and OpenCV headers never meet. Each times only the peer's own
// call, as the median of `reps` runs after a warm-up run, in milliseconds; conversion into the
// peer's types (and Open3D's target normals) happens before the clock starts. Poses are
// row-major 4x4 source_to_target matrices.
#pragma once

#include <array>
#include <cstdint>
#include <string>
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

// A merge method's one run in its own process (bench/merge/merge_methods.h), after its input is
// in the method's own types and the arrays it came in are freed.
struct MeshRun {
  double ms = 0;
  long input_rss_kb = 0;  // resident once the input is in the method's types, before the clock
  long peak_rss_kb = 0;   // the process's peak resident size when the method has finished
  std::vector<float> vertices;       // 3 a vertex, world frame, mm
  std::vector<std::uint32_t> faces;  // 3 vertex indices a triangle
  std::string notes;                 // what the method did, for the report
};

// One view's depth for Open3D: float mm, width x height row-major, NaN where none; the camera's
// world_to_camera pose, row-major.
struct DepthView {
  std::vector<float> depth;
  Matrix4 world_to_camera;
};

// Open3D ScalableTSDFVolume (no colour, its default 16^3 voxel units and depth sampling stride),
// every view integrated (Integrate), then ExtractTriangleMesh; the clock runs over both. `camera`
// is the pinhole of every view (its distortion must be zero). Units are mm throughout.
MeshRun open3dTsdf(std::vector<DepthView> views, const CameraIntrinsics& camera, double voxel_mm,
                   double truncation_mm);

// Open3D CreateFromPointCloudPoisson of `points` with `normals` (3 floats each, world frame) at
// octree `depth`, its defaults otherwise, then the vertices whose density is below the
// `trim_quantile` quantile of the densities removed (RemoveVerticesByMask), as Open3D's tutorial
// trims; the clock runs over both.
MeshRun open3dPoisson(std::vector<float> points, std::vector<float> normals, int depth,
                      double trim_quantile);

}  // namespace gridscan::bench
