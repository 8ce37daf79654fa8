#include <gtest/gtest.h>

#include <cmath>

#include "sim/scene/named_scenes.h"
#include "sim/scene/shapes.h"
#include "sim/scene/solid.h"

namespace gridscan::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Shapes, SpansOfSphereBoxAndCylinder) {
  const Eigen::Vector3d o(0, 0, -10), d(0, 0, 2);
  const auto sphere = raySpan(Sphere{3}, o, d);
  ASSERT_TRUE(sphere);
  EXPECT_DOUBLE_EQ(sphere->t_in, 3.5);
  EXPECT_DOUBLE_EQ(sphere->t_out, 6.5);
  EXPECT_TRUE(sphere->normal_in.isApprox(Eigen::Vector3d(0, 0, -1)));
  const auto box = raySpan(Box{{1, 2, 4}}, Eigen::Vector3d(0.5, 0, -10), d);
  ASSERT_TRUE(box);
  EXPECT_DOUBLE_EQ(box->t_in, 3);
  EXPECT_DOUBLE_EQ(box->t_out, 7);
  EXPECT_FALSE(raySpan(Box{{1, 2, 4}}, Eigen::Vector3d(1.5, 0, -10), d));
  // A cylinder crossed sideways meets its curved side, along its axis its caps.
  const auto side = raySpan(Cylinder{2, 5}, Eigen::Vector3d(-10, 0, 1), Eigen::Vector3d(1, 0, 0));
  ASSERT_TRUE(side);
  EXPECT_DOUBLE_EQ(side->t_in, 8);
  EXPECT_TRUE(side->normal_in.isApprox(Eigen::Vector3d(-1, 0, 0)));
  const auto cap = raySpan(Cylinder{2, 5}, Eigen::Vector3d(1, 0, -10), Eigen::Vector3d(0, 0, 1));
  ASSERT_TRUE(cap);
  EXPECT_DOUBLE_EQ(cap->t_in, 5);
  EXPECT_DOUBLE_EQ(cap->t_out, 15);
  EXPECT_FALSE(raySpan(Cylinder{2, 5}, Eigen::Vector3d(3, 0, -10), Eigen::Vector3d(0, 0, 1)));
  const auto plane =
      rayHit(Plane{1, 1}, Eigen::Vector3d(0.5, 0, 4), Eigen::Vector3d(0, 0, -2), 0, kInf);
  ASSERT_TRUE(plane);
  EXPECT_DOUBLE_EQ(*plane, 2);
  EXPECT_FALSE(rayHit(Plane{1, 1}, Eigen::Vector3d(1.5, 0, 4), Eigen::Vector3d(0, 0, -1), 0, kInf));
}

// Straight down onto the part, from above its highest point.
std::optional<SolidHit> down(const Solid& part, double x, double y) {
  return rayHit(part, Eigen::Vector3d(x, y, 100), Eigen::Vector3d(0, 0, -1), 0, kInf);
}

TEST(Shapes, ThePartHasStepsHolesAChamferAndAGroove) {
  const Scene scene = namedScene("part");
  const Solid& part = std::get<Solid>(scene.objects.at(1).shape);
  auto height = [&](double x, double y) {
    const auto hit = down(part, x, y);
    return hit ? 100 - hit->t : -1.0;
  };
  EXPECT_DOUBLE_EQ(height(50, 0), 20);   // base top
  EXPECT_DOUBLE_EQ(height(-10, 0), 35);  // step top
  EXPECT_DOUBLE_EQ(height(8, 0), 32);    // on the chamfer, x + z = 40
  EXPECT_TRUE(down(part, 8, 0)->normal.isApprox(Eigen::Vector3d(1, 0, 1).normalized()));
  EXPECT_DOUBLE_EQ(height(38, 20), -1);    // through hole: down to the table
  EXPECT_DOUBLE_EQ(height(-35, 15), 23);   // blind hole floor
  EXPECT_DOUBLE_EQ(height(-35, -20), 20);  // narrow deep hole floor
  EXPECT_DOUBLE_EQ(height(35, -12), 32);   // boss top
  EXPECT_DOUBLE_EQ(height(50, -33), 15);   // groove floor
  EXPECT_DOUBLE_EQ(height(70, 0), -1);     // beside the part
  // The hole's wall faces into the hole.
  const auto wall = rayHit(part, Eigen::Vector3d(-35, 15, 30), Eigen::Vector3d(1, 0, 0), 0, kInf);
  ASSERT_TRUE(wall);
  EXPECT_DOUBLE_EQ(wall->t, 8);
  EXPECT_TRUE(wall->normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  // From inside the material the solid reports the start.
  const auto inside = rayHit(part, Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, 0, 1), 0, kInf);
  ASSERT_TRUE(inside);
  EXPECT_EQ(inside->t, 0);
}

}  // namespace
}  // namespace gridscan::sim
