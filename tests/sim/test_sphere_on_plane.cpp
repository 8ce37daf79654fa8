#include <gtest/gtest.h>

#include <cmath>

#include "sim/sphere_on_plane.h"

namespace gridscan::sim {
namespace {

TEST(SphereOnPlane, DepthAlongTheAxisHitsTheSphereFront) {
  const SphereOnPlane scene;
  EXPECT_DOUBLE_EQ(scene.depthAlong(0, 0), scene.sphere_centre.z() - scene.sphere_radius);
}

TEST(SphereOnPlane, RaysBesideTheSphereHitThePlaneAndOutsideItMiss) {
  const SphereOnPlane scene;
  EXPECT_DOUBLE_EQ(scene.depthAlong(60.0 / 450.0, 0), scene.plane_z);
  EXPECT_TRUE(std::isnan(scene.depthAlong(80.0 / 450.0, 0)));
}

}  // namespace
}  // namespace gridscan::sim
