// Projective nearest-point search (paper 4.3) against an exact search, on two views of the
// sphere-on-plane scene some degrees apart.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/representations.h"
#include "pipeline/geometry/nearest_point.h"
#include "pipeline/geometry/normals.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"

namespace gridscan {
namespace {

// Exact nearest neighbour among a patch's world points within `radius`: a uniform grid of cells
// of that size, of which the 27 around a query hold every point within `radius` of it.
class ExactSearch {
 public:
  ExactSearch(const DepthPatch& patch, double radius) : radius_(radius) {
    std::vector<std::pair<std::int64_t, std::int32_t>> keyed;
    for (int v = 0; v < patch.height(); ++v)
      for (int u = 0; u < patch.width(); ++u)
        if (patch.valid(u, v)) {
          const Eigen::Vector3d p = patch.worldPoint(u, v);
          keyed.push_back({key(cellOf(p)), v * patch.width() + u});
          points_.push_back(p);
        }
    std::vector<std::size_t> order(keyed.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return keyed[a].first < keyed[b].first; });
    std::vector<Eigen::Vector3d> sorted;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const auto [cell_key, pixel] = keyed[order[k]];
      sorted.push_back(points_[order[k]]);
      pixel_.push_back(pixel);
      auto [it, fresh] = cells_.try_emplace(cell_key, k, k + 1);
      if (!fresh) it->second.second = k + 1;
    }
    points_ = std::move(sorted);
  }

  // The pixel index of the nearest point within the radius (-1 if none) and its distance.
  std::pair<std::int32_t, double> nearest(const Eigen::Vector3d& q) const {
    const Eigen::Vector3i c = cellOf(q);
    std::pair<std::int32_t, double> best{-1, radius_};
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto found = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (found == cells_.end()) continue;
          for (std::size_t k = found->second.first; k < found->second.second; ++k) {
            const double d = (points_[k] - q).norm();
            if (d < best.second) best = {pixel_[k], d};
          }
        }
    return best;
  }

 private:
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const {
    return (p / radius_).array().floor().cast<int>();
  }
  static std::int64_t key(const Eigen::Vector3i& c) {
    return (std::int64_t(c.x() + (1 << 20)) << 42) | (std::int64_t(c.y() + (1 << 20)) << 21) |
           std::int64_t(c.z() + (1 << 20));
  }

  double radius_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::int32_t> pixel_;
  std::unordered_map<std::int64_t, std::pair<std::size_t, std::size_t>> cells_;
};

// Equal, NaN included.
bool sameBits(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::memcmp(a.data(), b.data(), sizeof(float) * 3) == 0;
}

class NearestPointScene : public ::testing::Test {
 protected:
  std::shared_ptr<const CameraModel> camera = CameraModel::shared(sim::defaultCameraIntrinsics());
  sim::SphereOnPlane scene;
  DepthPatch target = sim::renderDepth(scene, camera);
  // About 9.2 degrees around the vertical and 2.9 around the horizontal (9.6 in all), orbiting
  // the sphere.
  DepthPatch source =
      sim::renderDepth(scene, camera, sim::orbitPose(scene.sphere_centre, {0.05, 0.16, 0.0}));
};

TEST_F(NearestPointScene, TheSecondViewSeesTheSameSceneThroughItsPose) {
  ASSERT_GT(source.validCount(), 700000u);
  double worst = 0;
  for (int v = 0; v < source.height(); v += 3)
    for (int u = 0; u < source.width(); u += 3) {
      if (!source.valid(u, v)) continue;
      const Eigen::Vector3d p = source.worldPoint(u, v);
      const double sphere = std::abs((p - scene.sphere_centre).norm() - scene.sphere_radius);
      worst = std::max(worst, std::min(sphere, std::abs(p.z() - scene.plane_z)));
    }
  EXPECT_LT(worst, 1e-3);
}

// The fraction of overlap queries (source points with a target point within 0.3 mm, about 2.5
// pixel footprints) whose match is the exact nearest point.
double recall(const DepthPatch& source, const DepthPatch& target, const char* what,
              int window = 5) {
  const double overlap_radius = 0.3;
  const ExactSearch exact(target, overlap_radius);
  NearestPointOptions options;
  options.window = window;
  const NearestPoints found = nearestPoints(source, target, options);
  std::size_t overlap = 0, hits = 0, queries = 0;
  for (int v = 0; v < source.height(); ++v)
    for (int u = 0; u < source.width(); ++u) {
      if (!source.valid(u, v)) continue;
      ++queries;
      const auto [truth, truth_distance] = exact.nearest(source.worldPoint(u, v));
      if (truth < 0) continue;
      ++overlap;
      const std::int32_t ours = found.index(u, v);
      // A different pixel at the same distance (within float rounding) is a tie, not a miss.
      hits +=
          ours == truth || (ours >= 0 && std::abs(found.distance(u, v) - truth_distance) < 2e-4);
    }
  const double r = double(hits) / double(overlap);
  std::printf(
      "nearest point, %dx%d window, %s: recall %.5f (%zu of %zu overlap queries; %zu queries)\n",
      window, window, what, r, hits, overlap, queries);
  EXPECT_GT(overlap, 300000u);
  return r;
}

TEST_F(NearestPointScene, RecallAgainstAnExactSearchInTheOverlap) {
  EXPECT_GE(recall(source, target, "views 9.6 degrees apart"), 0.995);
  const DepthPatch far =
      sim::renderDepth(scene, camera, sim::orbitPose(scene.sphere_centre, {-0.2, 0.35, 0.0}));
  EXPECT_GE(recall(far, target, "views 23 degrees apart"), 0.995);
  // The measure has teeth: the projected pixel alone (a 1x1 window) fails it, at about 0.93.
  EXPECT_LT(recall(far, target, "views 23 degrees apart", 1), 0.99);
}

TEST_F(NearestPointScene, TheFastPathMatchesTheReferencePathOnEveryRepresentation) {
  const NearestPoints fast = nearestPoints(source, target);
  NearestPointOptions two;
  two.threads = 2;
  const NearestPoints parallel = nearestPoints(source, target, two);
  for (std::size_t i = 0; i < fast.index.size(); ++i) ASSERT_EQ(parallel.index[i], fast.index[i]);

  const Pose s2t = target.pose().inverse() * source.pose();
  auto agreement = [&](const NearestPoints& other) {
    std::size_t same = 0, valid = 0;
    double worst = 0;
    for (std::size_t i = 0; i < fast.index.size(); ++i) {
      if (fast.index[i] < 0 && other.index[i] < 0) continue;
      ++valid;
      if (fast.index[i] != other.index[i]) continue;
      ++same;
      worst = std::max(worst, double(std::abs(fast.distance[i] - other.distance[i])));
    }
    EXPECT_LT(worst, 1e-4);
    return double(same) / double(valid);
  };
  EXPECT_GT(agreement(nearestPoints(source, s2t, target)), 0.9995);
  EXPECT_GT(agreement(nearestPoints(PointArray(source), s2t, PointArray(target))), 0.9995);
  EXPECT_GT(agreement(nearestPoints(PointerArray(source), s2t, PointerArray(target))), 0.9995);
  EXPECT_GT(agreement(nearestPoints(DepthArray(source), s2t, DepthArray(target))), 0.9995);
  // Every window the vector search takes (1 to 7), and one it does not; chunks on 3 threads.
  for (const int window : {1, 3, 7, 9}) {
    NearestPointOptions o;
    o.window = window;
    const NearestPoints reference = nearestPoints(source, s2t, target, o);
    o.threads = 3;
    const NearestPoints ours = nearestPoints(source, target, o);
    std::size_t same = 0, valid = 0;
    for (std::size_t i = 0; i < ours.index.size(); ++i) {
      valid += ours.index[i] >= 0 || reference.index[i] >= 0;
      same += ours.index[i] >= 0 && ours.index[i] == reference.index[i];
    }
    EXPECT_GT(double(same) / double(valid), 0.9995) << "window " << window;
  }
}

TEST_F(NearestPointScene, APatchAgainstItselfFindsEachPixel) {
  const NearestPoints self = nearestPoints(target, target);
  for (int v = 0; v < target.height(); v += 3)
    for (int u = 0; u < target.width(); u += 3) {
      if (!target.valid(u, v)) {
        EXPECT_EQ(self.index(u, v), -1);
        EXPECT_TRUE(std::isnan(self.distance(u, v)));
        continue;
      }
      ASSERT_EQ(self.index(u, v), v * target.width() + u);
      ASSERT_EQ(self.distance(u, v), 0.0f);
    }
}

TEST_F(NearestPointScene, OneQueryAgreesWithTheBatchAndReturnsTheNormal) {
  const NormalMap normals = pointNormals(target);
  const NearestPoints batch = nearestPoints(source, target, {}, &normals);
  ASSERT_EQ(batch.normal.width(), source.width());
  int checked = 0;
  for (int v = 100; v < source.height(); v += 97)
    for (int u = 50; u < source.width(); u += 89) {
      if (!source.valid(u, v)) continue;
      const NearestPoint one = nearestPoint(target, source.worldPoint(u, v), {}, &normals);
      if (!one.found()) {
        EXPECT_EQ(batch.index(u, v), -1);
        continue;
      }
      ++checked;
      EXPECT_EQ(one.v * target.width() + one.u, batch.index(u, v));
      EXPECT_NEAR(one.distance, batch.distance(u, v), 1e-4);
      const Eigen::Vector3f truth = normals(one.u, one.v);
      EXPECT_TRUE(sameBits(one.normal, truth));
      EXPECT_TRUE(sameBits(batch.normal(u, v), truth));
    }
  EXPECT_GT(checked, 50);
  EXPECT_TRUE(nearestPoints(source, target).normal.x.empty());
}

TEST_F(NearestPointScene, WindowDistanceAndViewLimitsAreHonoured) {
  // Behind the camera, and far off to the side (where the distortion polynomial folds back).
  EXPECT_FALSE(nearestPoint(target, {0, 0, -400}).found());
  EXPECT_FALSE(nearestPoint(target, {4000, 0, 400}).found());
  // A point 1 mm in front of the plane: found within 1.01 mm, not within 0.99.
  const Eigen::Vector3d q(60, 0, 449);
  const NearestPoint near = nearestPoint(target, q);
  ASSERT_TRUE(near.found());
  EXPECT_NEAR(near.distance, 1.0, 0.01);  // the nearest sample is up to 0.1 mm aside
  NearestPointOptions tight;
  tight.max_distance = 0.99f;
  EXPECT_FALSE(nearestPoint(target, q, tight).found());
  // A window of 1 looks at the projected pixel only.
  NearestPointOptions one;
  one.window = 1;
  const NearestPoint exact = nearestPoint(target, target.worldPoint(700, 300), one);
  EXPECT_EQ(exact.u, 700);
  EXPECT_EQ(exact.v, 300);
  for (const int bad : {0, 4, -3}) {
    NearestPointOptions o;
    o.window = bad;
    EXPECT_THROW(nearestPoint(target, q, o), Error);
  }
  NearestPointOptions negative;
  negative.threads = -1;
  EXPECT_THROW(nearestPoints(source, target, negative), Error);
  const NormalMap wrong{Grid<float>(2, 2), Grid<float>(2, 2), Grid<float>(2, 2)};
  EXPECT_THROW(nearestPoints(source, target, {}, &wrong), Error);
}

}  // namespace
}  // namespace gridscan
