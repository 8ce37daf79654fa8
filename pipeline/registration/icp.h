// Pairwise alignment: point-to-plane ICP with projective correspondences (paper 4.3), coarse to
// fine over a depth pyramid, Gauss-Newton on se(3) with robust weights.
//
// Each source point, moved into the target camera by the current source_to_target pose, is
// projected through the target's full camera model (projection.h, distortion included) to its
// nearest pixel; the target point and normal there are its correspondence. No window search: the
// nearest-in-3D choice among noisy candidates would pull the residuals towards zero, and
// point-to-plane needs only a point on the right plane. A correspondence is rejected when the two
// points are farther apart than the level's max_distance, when the two normals differ by more
// than max_normal_angle_deg, or when either pixel has no normal. The residual is the distance
// along the target normal, r = n . (R p + t - q), weighted by the robust kernel.
//
// Failure is reported, never a wrong pose: a pair with too few correspondences or too little
// overlap at any level, a system that leaves a motion unconstrained (a plane slides along itself
// and turns about its normal), no convergence at the finest level, or a residual too large gives
// no pose, only a reason.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/pose.h"
#include "pipeline/geometry/connectivity.h"
#include "pipeline/geometry/normals.h"

namespace gridscan {

enum class RobustKernel {
  kNone,   // least squares
  kHuber,  // weight 1 up to the scale, scale / |r| beyond
  kTukey,  // biweight (1 - (r / scale)^2)^2, 0 beyond the scale
};

struct IcpLevel {
  int iterations = 10;       // Gauss-Newton steps at most at this level
  float max_distance = 1.0;  // mm: correspondences farther apart are rejected
};

struct IcpOptions {
  // levels[k] runs on pyramid level k (every 2^k-th pixel of every 2^k-th row), from the last
  // (coarsest) to levels[0] (every pixel). The coarse levels bring a start up to 5 degrees and
  // 20 mm off into the fine levels' reach; their distances shrink with the expected error.
  std::vector<IcpLevel> levels = {{10, 0.2f}, {10, 1.0f}, {10, 5.0f}, {20, 30.0f}};
  // The last level run: 0 for every pixel; 1 stops at every 2nd pixel of every 2nd row, in about
  // a quarter of the time, but 20x the error on the bench pair (its 1 mm gate lets in pairs that
  // straddle an edge; docs/registration.md).
  int finest_level = 0;
  // Correspondences whose normals differ by more than this are rejected (degrees).
  float max_normal_angle_deg = 45;
  // Pixels whose confidence (fringe modulation) is below this are left out of the pyramid, as
  // source and as target; patches without confidence keep every point.
  float min_confidence = 0;
  RobustKernel kernel = RobustKernel::kHuber;
  // The kernel's scale as a fraction of the level's max_distance.
  float kernel_scale = 0.25f;
  // A level has converged when a step turns by less than rotation_tolerance (radians) and moves
  // the source's centroid by less than translation_tolerance (mm). A level above the finest
  // also stops when a step undoes the last one (its correspondences flip between two sets),
  // after half that step.
  double rotation_tolerance = 1e-6;
  double translation_tolerance = 1e-4;
  // A level has also converged when a step is below this fraction of the pose's standard
  // deviation that the residuals imply (its Mahalanobis length under sigma^2 (J^T W J)^-1, sigma
  // the RMS residual): on noisy data the correspondences keep flipping between pixels, and their
  // steps stay above the fixed tolerances while moving the pose by less than its noise (a
  // decoded 320x256 pair stepped 0.13 to 0.16 sigma, 4e-4 mm, for 25 iterations). A quarter sigma
  // adds 3% to the pose's RMS error at most.
  double noise_tolerance = 0.25;
  // Failure thresholds. At every level: fewer correspondences than min_correspondences, or a
  // smaller overlap (correspondences over the source's valid points at that level) than
  // min_overlap. At the end: a smallest eigenvalue of the normalised system
  // (IcpResult::constraint) below min_constraint, which also damps every step's weak motions;
  // an RMS residual above max_rms (mm).
  std::size_t min_correspondences = 200;
  double min_overlap = 0.05;
  double min_constraint = 1e-4;
  double max_rms = 0.5;
  // For the normals of the pyramid.
  ConnectivityOptions connectivity{};
  // Rows of the source run on this many threads (0 = one per hardware thread); the sums are made
  // per fixed chunk of rows and added in row order, so every thread count gives the same pose.
  int threads = 1;
};

// A patch as ICP reads it: levels[k] keeps every 2^k-th pixel of every 2^k-th row from pixel
// (0, 0), with the camera's intrinsics scaled by 2^-k (fx, fy, cx, cy; the same distortion), which
// is exact for such a subsampling: level pixel u is full pixel 2^k u. Subsampling rather than
// averaging keeps every point a measured one: an average across a step or a silhouette would make
// points on neither surface, and the coarse levels only have to bring the pose into the fine
// levels' reach. normals[k] are each level's point normals (normals.h), their tangents spanning
// 2^k pixels, so the coarse normals are also the smoother ones. Built once per patch, a pyramid
// serves every pair the patch is in.
struct IcpPyramid {
  std::vector<DepthPatch> levels;
  std::vector<NormalMap> normals;
  // Per level: the valid points, their centroid (camera frame) and RMS distance from it (mm).
  std::vector<std::size_t> valid;
  std::vector<Eigen::Vector3d> centroid;
  std::vector<double> radius;
};

// The pyramid of `patch` for options.levels.size() levels (gridscan::Error on invalid options).
IcpPyramid icpPyramid(const DepthPatch& patch, const IcpOptions& options);

enum class IcpFailure {
  kNone,
  kTooFewCorrespondences,  // fewer than min_correspondences at some level
  kInsufficientOverlap,    // overlap below min_overlap at some level
  kDegenerate,             // a motion the surfaces do not constrain (constraint < min_constraint)
  kNotConverged,           // the finest level's iterations ran out
  kResidualTooLarge,       // converged, but the RMS residual is above max_rms
};

struct IcpResult {
  // Maps source camera coordinates to target camera coordinates; set only when converged. The
  // corrected camera_to_world of the source is target.pose() * *source_to_target.
  std::optional<Pose> source_to_target;
  IcpFailure failure = IcpFailure::kNone;
  std::string message;  // what failed, with the numbers; empty when converged
  bool converged() const { return source_to_target.has_value(); }

  int iterations = 0;  // Gauss-Newton steps over all levels
  int level = 0;       // the level of the figures below: the last one run
  std::size_t correspondences = 0;
  double overlap = 0;  // correspondences / the source's valid points at that level
  double rms = 0;      // mm: RMS point-to-plane residual of the correspondences, unweighted
  // J^T W J of the last iteration (its pose within the tolerances of the final one), for the
  // perturbation delta = (rx, ry, rz, tx, ty, tz) applied on the left in the target camera
  // frame (true source_to_target = exp(delta) * estimate; radians and mm). With per-residual
  // noise sigma (mm) and weights near 1, the pose's covariance is sigma^2 * information^-1
  // (covariance()).
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  // The smallest eigenvalue of J^T W J normalised to unit weight, with rotation scaled by the
  // source points' RMS distance from their centroid: 1 for a motion every residual sees fully,
  // 0 for one none sees (a plane: sliding along it, turning about its normal).
  double constraint = 0;

  Eigen::Matrix<double, 6, 6> covariance(double sigma) const {
    return sigma * sigma * information.inverse();
  }
};

// The name of a failure ("too few correspondences", ...).
const char* icpFailureName(IcpFailure failure);

// Aligns `source` to `target` from `initial_source_to_target` (gridscan::Error on invalid options
// or pyramids of other level counts).
IcpResult alignPair(const IcpPyramid& source, const IcpPyramid& target,
                    const Pose& initial_source_to_target, const IcpOptions& options = {});
// The same from the patches, starting from their poses (target.pose()^-1 * source.pose()).
IcpResult alignPair(const DepthPatch& source, const DepthPatch& target,
                    const IcpOptions& options = {});

}  // namespace gridscan
