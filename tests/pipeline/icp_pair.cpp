#include "tests/pipeline/icp_pair.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "pipeline/geometry/nearest_point.h"
#include "sim/normal_rng.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"

namespace gridscan {

View renderView(const sim::Scene& scene, int view) {
  const sim::ViewRenderer renderer(sim::RigSpec{}, scene, view);
  return {renderer.truth().depth, renderer.truth().normal};
}

Overlap overlapOf(const DepthPatch& source, const DepthPatch& target) {
  const NearestPoints near = nearestPoints(source, target, {.window = 1, .max_distance = 0.5f});
  Overlap o;
  const Pose s2t = target.pose().inverse() * source.pose();
  for (int v = 0; v < source.height(); ++v)
    for (int u = 0; u < source.width(); ++u) {
      const std::int32_t match = near.index(u, v);
      if (match < 0) continue;
      o.source_points.push_back(source.point(u, v).cast<double>());
      o.source_pixel.push_back(v * source.width() + u);
      o.target_pixel.push_back(match);
      o.centroid_in_target += s2t * o.source_points.back();
    }
  o.centroid_in_target /= double(o.source_points.size());
  return o;
}

const PartPair& partPair() {
  static const PartPair pair = [] {
    const sim::Scene part = sim::namedScene("part");
    PartPair p{renderView(part, 1), renderView(part, 0), {}, {}};
    p.truth = p.target.depth.pose().inverse() * p.source.depth.pose();
    p.overlap = overlapOf(p.source.depth, p.target.depth);
    return p;
  }();
  return pair;
}

Pose perturbed(const Pose& truth, const Eigen::Vector3d& centre, const Eigen::Vector3d& axis,
               double degrees, const Eigen::Vector3d& direction, double shift_mm) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(degrees * kDegree, axis.normalized()).matrix();
  const Pose error{r, centre - r * centre + shift_mm * direction.normalized()};
  return error * truth;
}

PoseError poseError(const Pose& estimate, const Pose& truth, const Overlap& overlap) {
  PoseError e;
  e.degrees = Eigen::AngleAxisd(estimate.rotation * truth.rotation.transpose()).angle() / kDegree;
  e.centre_mm = (estimate.translation - truth.translation).norm();
  double sum = 0;
  for (const Eigen::Vector3d& p : overlap.source_points)
    sum += (estimate * p - truth * p).squaredNorm();
  e.rms_mm = std::sqrt(sum / double(overlap.source_points.size()));
  return e;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> startDirections(int n) {
  std::mt19937 rng(18);
  std::normal_distribution<double> normal;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
    Eigen::Vector3d shift(normal(rng), normal(rng), normal(rng));
    out.push_back({axis.normalized(), shift.normalized()});
  }
  return out;
}

Pose farStart(const PartPair& p) {
  const auto [axis, shift] = startDirections(1)[0];
  return perturbed(p.truth, p.overlap.centroid_in_target, axis, 5, shift, 20);
}

DepthPatch noisy(const DepthPatch& truth, double sigma, std::uint64_t seed) {
  DepthPatch patch = truth;
  sim::NormalRng rng(seed);
  for (std::size_t i = 0; i < patch.depth().size(); ++i) patch.depth()[i] += float(sigma * rng());
  return patch;
}

}  // namespace gridscan
