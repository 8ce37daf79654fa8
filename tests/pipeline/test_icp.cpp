// Point-to-plane projective ICP (pipeline/registration/icp.h) on views 1 (source) and 0 (target)
// of the simulator's `part` turntable, 45 degrees apart, against the simulator's truth poses
// (icp_pair.h: the pair, the start errors and how errors are measured).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/registration/icp.h"
#include "sim/scene/named_scenes.h"
#include "tests/pipeline/icp_pair.h"

namespace gridscan {
namespace {

TEST(Icp, NoiseFreeConvergesFromUpTo5DegreesAnd20mmToBelowAHundredthDegreeAndMm) {
  const PartPair& p = partPair();
  const IcpOptions options{.threads = 2};
  const IcpPyramid source = icpPyramid(p.source.depth, options);
  const IcpPyramid target = icpPyramid(p.target.depth, options);
  PoseError worst{0, 0, 0};
  int runs = 0;
  for (const auto& [axis, shift] : startDirections(6))
    for (const auto& [degrees, mm] : {std::pair{5.0, 20.0}, {2.0, 5.0}, {5.0, 0.0}, {0.0, 20.0}}) {
      const Pose start = perturbed(p.truth, p.overlap.centroid_in_target, axis, degrees, shift, mm);
      const IcpResult r = alignPair(source, target, start, options);
      ASSERT_TRUE(r.converged()) << degrees << " deg, " << mm << " mm: " << r.message;
      const PoseError e = poseError(*r.source_to_target, p.truth, p.overlap);
      worst = {std::max(worst.degrees, e.degrees), std::max(worst.centre_mm, e.centre_mm),
               std::max(worst.rms_mm, e.rms_mm)};
      EXPECT_LT(e.degrees, 0.01) << degrees << " deg, " << mm << " mm";
      EXPECT_LT(e.centre_mm, 0.01) << degrees << " deg, " << mm << " mm";
      EXPECT_LT(e.rms_mm, 0.01) << degrees << " deg, " << mm << " mm";
      if (++runs == 1)
        std::printf(
            "5 deg 20 mm start: %d iterations, %zu correspondences, overlap %.3f, rms %.2e "
            "mm, constraint %.3f\n",
            r.iterations, r.correspondences, r.overlap, r.rms, r.constraint);
    }
  std::printf(
      "noise-free, %d starts up to 5 deg and 20 mm: worst error %.2e deg, %.2e mm at the "
      "camera centre, %.2e mm RMS over %zu overlap points\n",
      runs, worst.degrees, worst.centre_mm, worst.rms_mm, p.overlap.source_points.size());
}

// The floor the noise implies. A depth error e along the pixel's ray moves the point by
// e * ray, so the residual n . (R p + t - q) changes by e_s (n_s . ray_s) - e_t (n_t . ray_t)
// (n_s, n_t: the surface normal in each camera): its variance is
// sigma^2 ((n_s . ray_s)^2 + (n_t . ray_t)^2), here from the simulator's truth normals, averaged
// over the overlap (its spread, uncorrelated with the Jacobians, averages out in J^T J). With unit
// weights (the Huber scale is well above the noise) the pose's covariance is then
// sigma_r^2 (J^T J)^-1, J^T J being the result's information matrix; the predicted RMS rotation
// error is the root of its rotation block's trace, and a point p's predicted displacement the
// root of trace(A C A^T), A = [-[p]x, I] for the left perturbation of icp.h.
struct Floor {
  double radians, centre_mm, rms_mm;
};

Floor noiseFloor(const PartPair& p, const IcpResult& r, double sigma) {
  const DepthPatch& s = p.source.depth;
  const DepthPatch& t = p.target.depth;
  double factor = 0;
  for (std::size_t i = 0; i < p.overlap.source_pixel.size(); ++i) {
    const int su = p.overlap.source_pixel[i] % s.width(),
              sv = p.overlap.source_pixel[i] / s.width();
    const int tu = p.overlap.target_pixel[i] % t.width(),
              tv = p.overlap.target_pixel[i] / t.width();
    const std::array<float, 3> ns = p.source.normal(su, sv), nt = p.target.normal(tu, tv);
    const Eigen::Vector3f rs = s.camera().ray(su, sv), rt = t.camera().ray(tu, tv);
    const double a = ns[0] * rs.x() + ns[1] * rs.y() + ns[2] * rs.z();
    const double b = nt[0] * rt.x() + nt[1] * rt.y() + nt[2] * rt.z();
    factor += a * a + b * b;
  }
  factor /= double(p.overlap.source_pixel.size());
  const Eigen::Matrix<double, 6, 6> c = r.covariance(sigma * std::sqrt(factor));
  auto displacement2 = [&](const Eigen::Vector3d& q) {
    Eigen::Matrix<double, 3, 6> a;
    a << 0, q.z(), -q.y(), 1, 0, 0, -q.z(), 0, q.x(), 0, 1, 0, q.y(), -q.x(), 0, 0, 0, 1;
    return (a * c * a.transpose()).trace();
  };
  double sum = 0;
  for (const Eigen::Vector3d& q : p.overlap.source_points) sum += displacement2(p.truth * q);
  return {std::sqrt(c.topLeftCorner<3, 3>().trace()), std::sqrt(displacement2(p.truth.translation)),
          std::sqrt(sum / double(p.overlap.source_points.size()))};
}

TEST(Icp, WithDecoderNoiseTheErrorIsWithinTwiceTheFloorTheNoiseImplies) {
  const PartPair& p = partPair();
  const double sigma = 0.025;
  const IcpOptions options{.threads = 2};
  const auto directions = startDirections(4);
  double rotation2 = 0, centre2 = 0, rms2 = 0, floor_rotation2 = 0, floor_centre2 = 0,
         floor_rms2 = 0;
  for (std::size_t seed = 0; seed < directions.size(); ++seed) {
    const IcpPyramid source = icpPyramid(noisy(p.source.depth, sigma, 2 * seed + 1), options);
    const IcpPyramid target = icpPyramid(noisy(p.target.depth, sigma, 2 * seed + 2), options);
    const auto& [axis, shift] = directions[seed];
    const Pose start = perturbed(p.truth, p.overlap.centroid_in_target, axis, 5, shift, 20);
    const IcpResult r = alignPair(source, target, start, options);
    ASSERT_TRUE(r.converged()) << r.message;
    const PoseError e = poseError(*r.source_to_target, p.truth, p.overlap);
    const Floor f = noiseFloor(p, r, sigma);
    std::printf(
        "noise seed %zu: rms %.4f mm, error %.2e deg (floor %.2e), %.2e mm at the camera "
        "centre (floor %.2e), %.2e mm RMS over the overlap (floor %.2e)\n",
        seed, r.rms, e.degrees, f.radians / kDegree, e.centre_mm, f.centre_mm, e.rms_mm, f.rms_mm);
    rotation2 += e.degrees * e.degrees, centre2 += e.centre_mm * e.centre_mm;
    rms2 += e.rms_mm * e.rms_mm;
    floor_rotation2 += std::pow(f.radians / kDegree, 2), floor_centre2 += f.centre_mm * f.centre_mm;
    floor_rms2 += f.rms_mm * f.rms_mm;
  }
  const double rotation_ratio = std::sqrt(rotation2 / floor_rotation2);
  const double centre_ratio = std::sqrt(centre2 / floor_centre2);
  const double rms_ratio = std::sqrt(rms2 / floor_rms2);
  std::printf(
      "sigma %.3f mm, %zu seeds: RMS error over the floor: rotation %.2f, camera centre "
      "%.2f, overlap points %.2f\n",
      sigma, directions.size(), rotation_ratio, centre_ratio, rms_ratio);
  EXPECT_LT(rotation_ratio, 2);
  EXPECT_LT(centre_ratio, 2);
  EXPECT_LT(rms_ratio, 2);
}

TEST(Icp, APatchAgainstAShiftedAwayCopyFailsWithAReasonNotAPose) {
  const PartPair& p = partPair();
  const IcpOptions options{.threads = 2};
  const IcpPyramid target = icpPyramid(p.target.depth, options);
  // The target's own copy, placed 300 mm to the side: nothing of it projects onto the target.
  const IcpResult r =
      alignPair(target, target, Pose::fromAxisAngle({0, 0, 0}, {300, 0, 0}), options);
  EXPECT_FALSE(r.converged());
  EXPECT_FALSE(r.source_to_target.has_value());
  EXPECT_EQ(r.failure, IcpFailure::kTooFewCorrespondences);
  EXPECT_NE(r.message.find("too few correspondences"), std::string::npos) << r.message;
  std::printf("shifted away: %s\n", r.message.c_str());
  // Views 1 and 0 overlap by 0.72 of the source's points: asking for 0.8 fails.
  IcpOptions strict = options;
  strict.min_overlap = 0.8;
  const IcpPyramid source = icpPyramid(p.source.depth, options);
  const IcpResult partial = alignPair(source, target, p.truth, strict);
  EXPECT_EQ(partial.failure, IcpFailure::kInsufficientOverlap) << partial.message;
  std::printf("views 1 and 0 asking for 0.8 overlap: %s\n", partial.message.c_str());
}

TEST(Icp, TooFewIterationsIsNotConverged) {
  const PartPair& p = partPair();
  IcpOptions options{.threads = 2};
  for (IcpLevel& level : options.levels) level.iterations = 1;
  const IcpResult r = alignPair(icpPyramid(p.source.depth, options),
                                icpPyramid(p.target.depth, options), farStart(p), options);
  EXPECT_EQ(r.failure, IcpFailure::kNotConverged) << r.message;
  EXPECT_FALSE(r.source_to_target.has_value());
}

TEST(Icp, APlaneIsDegenerate) {
  // Two views of a plane, 10 degrees apart: it lets the pose slide along it and turn about its
  // normal.
  const sim::Scene plane = sim::namedScene("plane:views=2;arc=10");
  const View a = renderView(plane, 0), b = renderView(plane, 1);
  const IcpOptions options{.threads = 2};
  const IcpResult r = alignPair(a.depth, b.depth, options);
  EXPECT_EQ(r.failure, IcpFailure::kDegenerate) << r.message;
  EXPECT_FALSE(r.source_to_target.has_value());
  EXPECT_LT(r.constraint, options.min_constraint);
  std::printf("plane: %s\n", r.message.c_str());
}

TEST(Icp, AResidualAboveMaxRmsFails) {
  const PartPair& p = partPair();
  IcpOptions options{.threads = 2};
  options.max_rms = 0.01;  // below the 0.025 mm noise
  const IcpResult r =
      alignPair(icpPyramid(noisy(p.source.depth, 0.025, 7), options),
                icpPyramid(noisy(p.target.depth, 0.025, 8), options), p.truth, options);
  EXPECT_EQ(r.failure, IcpFailure::kResidualTooLarge) << r.message;
  EXPECT_FALSE(r.source_to_target.has_value());
  EXPECT_GT(r.rms, 0.01);
}

TEST(Icp, EveryThreadCountGivesTheSamePoseBitForBit) {
  const PartPair& p = partPair();
  const IcpOptions one{.threads = 1};
  const IcpPyramid source = icpPyramid(noisy(p.source.depth, 0.025, 3), one);
  const IcpPyramid target = icpPyramid(noisy(p.target.depth, 0.025, 4), one);
  const IcpResult reference = alignPair(source, target, farStart(p), one);
  ASSERT_TRUE(reference.converged()) << reference.message;
  for (int threads : {2, 3, 0}) {
    IcpOptions options = one;
    options.threads = threads;
    const IcpResult r = alignPair(source, target, farStart(p), options);
    ASSERT_TRUE(r.converged()) << r.message;
    EXPECT_EQ(r.source_to_target->rotation, reference.source_to_target->rotation) << threads;
    EXPECT_EQ(r.source_to_target->translation, reference.source_to_target->translation) << threads;
    EXPECT_EQ(r.information, reference.information) << threads;
    EXPECT_EQ(r.iterations, reference.iterations) << threads;
  }
}

TEST(Icp, InvalidOptionsAreErrors) {
  const PartPair& p = partPair();
  auto rejects = [&](auto change) {
    IcpOptions options;
    change(options);
    EXPECT_THROW(icpPyramid(p.target.depth, options), Error);
  };
  rejects([](IcpOptions& o) { o.levels.clear(); });
  rejects([](IcpOptions& o) { o.levels[1].iterations = 0; });
  rejects([](IcpOptions& o) { o.levels[0].max_distance = 0; });
  rejects([](IcpOptions& o) { o.max_normal_angle_deg = 0; });
  rejects([](IcpOptions& o) { o.min_overlap = 2; });
  rejects([](IcpOptions& o) { o.threads = -1; });
  rejects([](IcpOptions& o) { o.finest_level = 4; });
  rejects([](IcpOptions& o) { o.noise_tolerance = -0.1; });
  IcpOptions three;
  three.levels.resize(3);
  const IcpPyramid pyramid = icpPyramid(p.target.depth, IcpOptions{});
  EXPECT_THROW(alignPair(pyramid, pyramid, Pose::identity(), three), Error);
}

}  // namespace
}  // namespace gridscan
