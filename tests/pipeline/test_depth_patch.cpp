// DepthPatch and the paper's alternatives, against the analytic sphere-on-plane scene.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/error.h"
#include "pipeline/core/representations.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"

namespace gridscan {
namespace {

class DepthPatchScene : public ::testing::Test {
 protected:
  std::shared_ptr<const CameraModel> camera = CameraModel::shared(sim::defaultCameraIntrinsics());
  sim::SphereOnPlane scene;
  DepthPatch patch = sim::renderDepth(scene, camera);
};

TEST_F(DepthPatchScene, PointLiesOnTheAnalyticSurfaceAndProjectsBackToItsPixel) {
  double worst_surface = 0, worst_pixel = 0;
  std::size_t on_sphere = 0, on_plane = 0;
  for (int v = 0; v < patch.height(); v += 2)
    for (int u = 0; u < patch.width(); u += 2) {
      if (!patch.valid(u, v)) continue;
      const Eigen::Vector3d p = patch.point(u, v).cast<double>();
      const double sphere = std::abs((p - scene.sphere_centre).norm() - scene.sphere_radius);
      const double plane = std::abs(p.z() - scene.plane_z);
      const bool sphere_hit = sphere < plane;
      (sphere_hit ? on_sphere : on_plane)++;
      worst_surface = std::max(worst_surface, std::min(sphere, plane));
      worst_pixel = std::max(worst_pixel, (camera->project(p) - Eigen::Vector2d(u, v)).norm());
    }
  // float32 depth near 450 mm rounds to within 450 * 2^-24 = 2.7e-5 mm; the ray's float rounding
  // adds a similar amount.
  EXPECT_LT(worst_surface, 1e-4);
  EXPECT_LT(worst_pixel, 1e-3);
  EXPECT_GT(on_sphere, 10000u);
  EXPECT_GT(on_plane, 10000u);
}

TEST_F(DepthPatchScene, ValidCountAndAcquisitionRatioMatchTheScene) {
  std::size_t expected = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const Eigen::Vector2d n = camera->intrinsics().normalizedFromPixel({u, v});
      expected += !std::isnan(scene.depthAlong(n.x(), n.y()));
    }
  // A ray on the rectangle's border can flip between float and double rays; allow a border's worth.
  EXPECT_NEAR(double(patch.validCount()), double(expected), 8.0);
  EXPECT_NEAR(patch.acquisitionRatio(), 0.65, 0.03);
  EXPECT_DOUBLE_EQ(patch.acquisitionRatio(), double(patch.validCount()) / (1280.0 * 1024.0));
}

TEST_F(DepthPatchScene, WorldPointAppliesThePose) {
  const Pose pose = Pose::fromAxisAngle({0.1, -0.2, 0.3}, {10, 20, -30});
  patch.setPose(pose);
  const Eigen::Vector3d expected = pose * patch.point(640, 512).cast<double>();
  EXPECT_LT((patch.worldPoint(640, 512) - expected).norm(), 1e-9);
}

TEST_F(DepthPatchScene, RejectsGridsOfTheWrongSize) {
  EXPECT_THROW(DepthPatch(camera, Grid<float>(10, 10)), Error);
  EXPECT_THROW(patch.setConfidence(Grid<float>(1280, 1023)), Error);
  EXPECT_THROW(DepthPatch(nullptr), Error);
  patch.setTexture(Grid<float>(1280, 1024, 0.5f));
  EXPECT_TRUE(patch.hasTexture());
}

template <GridSurface S>
void expectSamePoints(const S& surface, const DepthPatch& patch, double tolerance) {
  ASSERT_EQ(surface.width(), patch.width());
  ASSERT_EQ(surface.height(), patch.height());
  for (int v = 0; v < patch.height(); v += 5)
    for (int u = 0; u < patch.width(); u += 5) {
      ASSERT_EQ(surface.valid(u, v), patch.valid(u, v)) << u << "," << v;
      if (!patch.valid(u, v)) continue;
      const Eigen::Vector3d diff =
          surface.point(u, v).template cast<double>() - patch.point(u, v).cast<double>();
      ASSERT_LT(diff.norm(), tolerance) << u << "," << v;
    }
}

TEST_F(DepthPatchScene, ThePapersRepresentationsReadTheSamePoints) {
  expectSamePoints(PointArray(patch), patch, 1e-4);
  expectSamePoints(PointerArray(patch), patch, 1e-4);
  expectSamePoints(DepthArray(patch), patch, 1e-4);
  EXPECT_EQ(PointerArray(patch).pointCount(), patch.validCount());
}

}  // namespace
}  // namespace gridscan
