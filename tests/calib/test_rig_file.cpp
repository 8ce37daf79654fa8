// The calibrated rig file (gridscan-rig version 2, with its uncertainty): a round trip, and a
// clear error naming the field for a missing field, a non-positive focal length and a camera
// resolution that is not the frames'.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "pipeline/io/calibration_file.h"
#include "sim/rig_spec.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

RigModel calibratedRig() {
  RigModel rig = sim::RigSpec().model();
  RigUncertainty u;
  u.camera = {0.37, 0.38, 0.74, 0.43, {1e-3, 2e-3, 1e-5, 2e-5, 3e-3}};
  u.projector = {0.18, 0.38, 0.41, 0.47, {4e-4, 5e-4, 6e-6, 7e-6, 8e-4}};
  u.rotation_rad = {1e-4, 2e-4, 3e-5};
  u.translation_mm = {0.015, 0.02, 0.1};
  u.baseline_mm = 0.0156;
  u.camera_rms_px = 0.044;
  u.projector_rms_px = 0.0033;
  u.views = 12;
  u.corners = 960;
  u.working_distance_mm = 390;
  u.camera_projection_px = 0.94;
  u.projector_projection_px = 0.54;
  u.depth_mm = 0.074;
  rig.uncertainty = u;
  return rig;
}

fs::path edited(const fs::path& dir, const char* name,
                const std::function<void(nlohmann::ordered_json&)>& edit) {
  const fs::path path = dir / name;
  saveRig(path, calibratedRig());
  nlohmann::ordered_json json = nlohmann::ordered_json::parse(std::ifstream(path));
  edit(json);
  std::ofstream(path) << json.dump(2);
  return path;
}

TEST(RigFile, UncertaintyRoundTripsAtVersion2) {
  const fs::path dir = testing::freshTestDir();
  saveRig(dir / "rig.json", calibratedRig());
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "rig.json"))["version"], 2);
  const RigModel loaded = loadRig(dir / "rig.json");
  ASSERT_TRUE(loaded.uncertainty.has_value());
  const RigUncertainty& a = *loaded.uncertainty;
  const RigUncertainty b = *calibratedRig().uncertainty;
  EXPECT_EQ(a.camera.cx, b.camera.cx);
  EXPECT_EQ(a.projector.distortion.k3, b.projector.distortion.k3);
  EXPECT_EQ(a.rotation_rad, b.rotation_rad);
  EXPECT_EQ(a.translation_mm, b.translation_mm);
  EXPECT_EQ(a.baseline_mm, b.baseline_mm);
  EXPECT_EQ(a.corners, b.corners);
  EXPECT_EQ(a.depth_mm, b.depth_mm);
  // A rig without one stays at version 1, which every reader of version 1 takes.
  RigModel plain = calibratedRig();
  plain.uncertainty.reset();
  saveRig(dir / "plain.json", plain);
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "plain.json"))["version"], 1);
  EXPECT_FALSE(loadRig(dir / "plain.json").uncertainty.has_value());
}

TEST(RigFile, BadFieldsAreNamed) {
  const fs::path dir = testing::freshTestDir();
  const auto error = [](const fs::path& path) { return testing::errorOf([&] { loadRig(path); }); };
  const std::string missing = error(
      edited(dir, "missing.json", [](auto& j) { j["uncertainty"]["projector"].erase("cy"); }));
  EXPECT_CONTAINS(missing, "missing.json");
  EXPECT_CONTAINS(missing, "\"uncertainty.projector.cy\": missing");
  const std::string no_uncertainty =
      error(edited(dir, "none.json", [](auto& j) { j.erase("uncertainty"); }));
  EXPECT_CONTAINS(no_uncertainty, "\"uncertainty\": missing");
  const std::string negative =
      error(edited(dir, "negative.json", [](auto& j) { j["uncertainty"]["baseline_mm"] = -0.1; }));
  EXPECT_CONTAINS(negative, "\"uncertainty.baseline_mm\"");
  EXPECT_CONTAINS(negative, "must not be negative");
  const std::string focal =
      error(edited(dir, "focal.json", [](auto& j) { j["camera"]["fx"] = 0; }));
  EXPECT_CONTAINS(focal, "focal.json: camera");
  EXPECT_CONTAINS(focal, "fx and fy must be positive");
  const std::string missing_focal =
      error(edited(dir, "nofx.json", [](auto& j) { j["projector"].erase("fy"); }));
  EXPECT_CONTAINS(missing_focal, "\"projector.fy\": missing");
  const std::string corrupt = testing::errorOf([&] {
    std::ofstream(dir / "corrupt.json") << "{\"format\": \"gridscan-rig\", \"version\": 2, \"cam";
    loadRig(dir / "corrupt.json");
  });
  EXPECT_CONTAINS(corrupt, "corrupt.json: not valid JSON");
}

TEST(RigFile, CameraResolutionMustMatchTheFrames) {
  const RigModel rig = calibratedRig();
  EXPECT_NO_THROW(rig.requireCameraSize(1280, 1024, "rig.json"));
  EXPECT_CONTAINS(testing::errorOf([&] { rig.requireCameraSize(640, 1024, "rig.json"); }),
                  "rig.json: field \"camera.width\": 1280 does not match the camera's 640");
  EXPECT_CONTAINS(testing::errorOf([&] { rig.requireCameraSize(1280, 512, "rig.json"); }),
                  "field \"camera.height\"");
}

}  // namespace
}  // namespace gridscan
