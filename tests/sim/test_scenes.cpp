#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "pipeline/core/error.h"
#include "sim/scene/named_scenes.h"
#include "sim/scene/views.h"

namespace gridscan::sim {
namespace {

std::string sceneError(const std::string& spec) {
  try {
    namedScene(spec);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(NamedScenes, UnknownScenesAndBadOptionsGiveClearErrors) {
  EXPECT_EQ(sceneError("teapot"),
            "unknown scene \"teapot\" (valid: plane, sphere-on-plane, board, board-session, part)");
  EXPECT_EQ(sceneError("board:colz=9"),
            "scene \"board:colz=9\": colz: unknown key (valid: cols, rows, square, margin, "
            "distance, tilt, views, arc)");
  EXPECT_EQ(sceneError("board:cols=nine"),
            "scene \"board:cols=nine\": cols: expected an integer in 2..100, got \"nine\"");
  EXPECT_NE(sceneError("board:cols=1").find("cols: expected an integer in 2..100, got \"1\""),
            std::string::npos);
  EXPECT_NE(sceneError("board:cols=9.5").find("cols: expected an integer"), std::string::npos);
  EXPECT_EQ(sceneError("plane:tilt=10"),
            "scene \"plane:tilt=10\": tilt: expected 2 numbers separated by ',', each in -80..80, "
            "got \"10\"");
  EXPECT_NE(sceneError("plane:distance=1e9").find("distance: expected a number in 50..5000"),
            std::string::npos);
  EXPECT_NE(sceneError("plane:distance").find("distance: expected key=value"), std::string::npos);
  EXPECT_NE(sceneError("part:views=4;views=5").find("views: given twice"), std::string::npos);
  EXPECT_EQ(sceneError("part:views=4"), "");
}

TEST(NamedScenes, ViewsAreCheckedAndTheTurntableCirclesThePart) {
  const Scene part = namedScene("part");
  ASSERT_EQ(part.views.size(), 8u);
  EXPECT_THROW(part.view(8), Error);
  EXPECT_THROW(part.view(-1), Error);
  try {
    part.view(9);
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "scene \"part\": view 9 is outside 0..7");
  }
  const Eigen::Vector3d centre(0, 0, 15);
  for (int i = 0; i < 8; ++i) {
    const Pose& pose = part.view(i);
    EXPECT_TRUE(pose.isRigid());
    EXPECT_NEAR((pose.translation - centre).norm(), 400, 1e-9);
    EXPECT_NEAR(pose.translation.z() - centre.z(), 400 * std::sin(std::numbers::pi / 4), 1e-9);
    // Each camera looks at the centre: it sits on the camera's optical axis.
    const Eigen::Vector3d in_camera = pose.inverse() * centre;
    EXPECT_NEAR(in_camera.x(), 0, 1e-9);
    EXPECT_NEAR(in_camera.y(), 0, 1e-9);
    // Image up is world up: the camera's y axis points down.
    EXPECT_LT(pose.rotation.col(1).z(), 0);
  }
  EXPECT_NEAR((part.view(0).translation - part.view(4).translation).norm(),
              2 * 400 * std::cos(std::numbers::pi / 4), 1e-9);
}

TEST(NamedScenes, BoardCarriesTheCheckerboard) {
  const Scene board = namedScene("board:cols=5;rows=4;square=20;distance=300;tilt=10,-5");
  ASSERT_EQ(board.objects.size(), 1u);
  const Object& object = board.objects[0];
  const auto& texture = std::get<Checkerboard>(object.albedo);
  EXPECT_EQ(texture.cols, 5);
  EXPECT_EQ(texture.rows, 4);
  EXPECT_EQ(object.pose.translation, Eigen::Vector3d(0, 0, 300));
  // Corner square dark, its neighbours light, the margin light.
  EXPECT_EQ(albedoAt(object.albedo, {-45, -35, 0}), texture.dark);
  EXPECT_EQ(albedoAt(object.albedo, {-25, -35, 0}), texture.light);
  EXPECT_EQ(albedoAt(object.albedo, {-25, -15, 0}), texture.dark);
  EXPECT_EQ(albedoAt(object.albedo, {-55, 0, 0}), texture.light);
}

TEST(NamedScenes, ArcViewsSpreadAboutTheSubject) {
  const Scene plane = namedScene("plane:views=3;arc=40");
  ASSERT_EQ(plane.views.size(), 3u);
  EXPECT_TRUE(plane.views[1].translation.isZero(1e-12));
  for (const Pose& pose : plane.views)
    EXPECT_NEAR((pose.translation - Eigen::Vector3d(0, 0, 400)).norm(), 400, 1e-9);
  const double angle =
      std::acos(plane.views[0].rotation.col(2).dot(plane.views[2].rotation.col(2)));
  EXPECT_NEAR(angle, 40 * std::numbers::pi / 180, 1e-9);
}

}  // namespace
}  // namespace gridscan::sim
