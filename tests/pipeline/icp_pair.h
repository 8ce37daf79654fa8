// The pair that the ICP tests and bench suite `merge` align: views 1 (source) and 0 (target) of
// the simulator's `part` turntable, 45 degrees apart, true depth, truth poses; and how they
// perturb a start and measure an error.
//
// Errors: rotation is the angle of R_estimate R_truth^T. Translation is measured twice: at the
// source camera's centre (|t_estimate - t_truth|, the source_to_target translation), and as the
// RMS displacement |estimate * p - truth * p| over the overlap's source points, what a user of
// the merged mesh sees. Starts turn about the overlap's centroid, so that "5 degrees and 20 mm"
// is an error of the part's placement, not a lever from the camera.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <numbers>
#include <utility>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/pose.h"
#include "sim/scene/scene.h"

namespace gridscan {

inline constexpr double kDegree = std::numbers::pi / 180;

// The source points of the overlap: valid source pixels with a target point within 0.5 mm at the
// truth pose (window-1 projective search).
struct Overlap {
  std::vector<Eigen::Vector3d> source_points;  // source camera frame
  std::vector<std::int32_t> source_pixel, target_pixel;
  Eigen::Vector3d centroid_in_target = Eigen::Vector3d::Zero();
};

struct View {
  DepthPatch depth;
  Grid<std::array<float, 3>> normal;  // the truth's, camera frame
};

// View `view` of `scene` on the default rig: the truth's depth (pose = camera_to_world) and
// normals.
View renderView(const sim::Scene& scene, int view);

struct PartPair {
  View source, target;
  Pose truth;  // source_to_target
  Overlap overlap;
};

Overlap overlapOf(const DepthPatch& source, const DepthPatch& target);

// Rendered once per process.
const PartPair& partPair();

// `truth` turned by `degrees` about `axis` through `centre` (target frame), then shifted by
// `shift_mm` along `direction`.
Pose perturbed(const Pose& truth, const Eigen::Vector3d& centre, const Eigen::Vector3d& axis,
               double degrees, const Eigen::Vector3d& direction, double shift_mm);

struct PoseError {
  double degrees, centre_mm, rms_mm;
};

PoseError poseError(const Pose& estimate, const Pose& truth, const Overlap& overlap);

// Directions of the start errors (unit axes and unit shifts), from a fixed seed.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> startDirections(int n);

// The 5 degree, 20 mm start along the first of startDirections.
Pose farStart(const PartPair& p);

// The truth depth with Gaussian noise of `sigma` mm per pixel, along z (what the decoder's depth
// noise is: docs/decoding.md measures 24.6 um RMS on sphere-on-plane).
DepthPatch noisy(const DepthPatch& truth, double sigma, std::uint64_t seed);

}  // namespace gridscan
