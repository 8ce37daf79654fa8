#include <gtest/gtest.h>

#include <string>

#include "pipeline/core/error.h"
#include "sim/default_rig.h"
#include "sim/rig_spec.h"

namespace gridscan::sim {
namespace {

TEST(RigSpec, DefaultRigConvergesOnTheCameraAxisAt400mm) {
  const RigSpec rig;
  EXPECT_NO_THROW(rig.validate("default rig"));
  const RigModel model = rig.model();
  EXPECT_NO_THROW(model.validate("default rig"));
  EXPECT_EQ(model.camera->intrinsics(), defaultCameraIntrinsics());
  const Eigen::Vector3d projector_centre = model.camera_to_projector.inverse().translation;
  EXPECT_NEAR(projector_centre.norm(), 180, 1e-9);  // the baseline
  // The camera's axis point at 400 mm lands near the middle of the projector image.
  const Eigen::Vector2d p =
      model.projector.project(model.camera_to_projector * Eigen::Vector3d(0, 0, 400));
  EXPECT_NEAR(p.x(), 456, 5);
  EXPECT_NEAR(p.y(), 568, 5);
  EXPECT_EQ(model.projector.intrinsics, defaultProjectorIntrinsics());
}

TEST(RigSpec, BadFieldsAreNamed) {
  auto message = [](const RigSpec& rig) -> std::string {
    try {
      rig.validate("test rig");
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  RigSpec rig;
  rig.camera.bit_depth = 10;
  EXPECT_EQ(message(rig), "test rig: camera.bit_depth = 10 is not 8 or 12");
  rig = RigSpec();
  rig.projector.gamma = 0;
  EXPECT_NE(message(rig).find("test rig: projector.gamma = 0"), std::string::npos);
  rig = RigSpec();
  rig.camera.exposure_us = -1;
  EXPECT_NE(message(rig).find("camera.exposure_us"), std::string::npos);
  rig = RigSpec();
  rig.camera.intrinsics.fx = 0;
  EXPECT_NE(message(rig).find("test rig: camera: focal lengths"), std::string::npos);
}

TEST(RigSpec, SameGeometryIgnoresSensorAndLightSettings) {
  RigSpec a, b;
  b.camera.exposure_us *= 2;
  b.projector.gamma = 1;
  b.ambient_e_per_us = 0;
  EXPECT_TRUE(a.sameGeometry(b));
  b.projector.intrinsics.fx += 1;
  EXPECT_FALSE(a.sameGeometry(b));
}

}  // namespace
}  // namespace gridscan::sim
