// 16-bit PNG depth export: round trip within half a unit, 0 = no point, the unit rule, the
// camera file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/png_depth.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// 16x12, all depths `depth` except a hole at (0, 0) and the largest, `largest`, at (5, 5).
DepthPatch smallPatch(float depth, float largest) {
  DepthPatch patch(CameraModel::shared(CameraIntrinsics{16, 12, 20, 20, 7.5, 5.5, {}}));
  patch.depth().fill(depth);
  patch.depth()(0, 0) = kNaN;
  patch.depth()(5, 5) = largest;
  return patch;
}

double writtenUnit(const DepthPatch& patch, const fs::path& dir) {
  writePngDepth(dir / "depth.png", patch);
  return readPngDepth(dir / "depth.png").unit_mm;
}

// Rendered once per binary run: the ray table and the render dominate a sanitizer build's time.
const DepthPatch& spherePatch() {
  static const DepthPatch patch =
      sim::renderDepth(sim::SphereOnPlane{}, CameraModel::shared(sim::defaultCameraIntrinsics()));
  return patch;
}

class PngDepthSphere : public ::testing::Test {
 protected:
  DepthPatch patch = spherePatch();
};

TEST_F(PngDepthSphere, RoundTripIsWithinHalfAUnit) {
  const fs::path dir = testing::freshTestDir();
  writePngDepth(dir / "sphere.png", patch);
  EXPECT_EQ(testing::filesIn(dir), (std::vector<std::string>{"sphere.camera.json", "sphere.png"}));

  const PngDepth png = readPngDepth(dir / "sphere.png");
  // 450 mm / 0.005 mm = 90000 does not fit in 65535; / 0.01 mm = 45000 does.
  EXPECT_EQ(png.unit_mm, 0.01);
  ASSERT_EQ(png.depth_mm.width(), 1280);
  ASSERT_EQ(png.depth_mm.height(), 1024);
  double worst = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      ASSERT_EQ(std::isnan(png.depth_mm(u, v)), !patch.valid(u, v)) << u << " " << v;
      if (patch.valid(u, v))
        worst = std::max(worst, std::abs(double(png.depth_mm(u, v)) - patch.depth()(u, v)));
    }
  // Half a unit, plus the float rounding of the decoded depth (450 mm * 2^-24).
  EXPECT_LE(worst, png.unit_mm / 2 + 3e-5);
  EXPECT_GT(worst, png.unit_mm / 4) << "a real rounding happened";
}

TEST_F(PngDepthSphere, ZeroMeansNoPoint) {
  const fs::path path = testing::freshTestDir() / "sphere.png";
  writePngDepth(path, patch);
  const cv::Mat raw = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const std::uint16_t value = raw.at<std::uint16_t>(v, u);
      if (patch.valid(u, v))
        ASSERT_EQ(value, std::lround(patch.depth()(u, v) / 0.01)) << u << " " << v;
      else
        ASSERT_EQ(value, 0) << u << " " << v;
    }
}

TEST_F(PngDepthSphere, CameraJsonDescribesTheDepth) {
  const Pose pose = Pose::fromAxisAngle({0.1, 0.2, -0.3}, {5, -6, 7});
  patch.setPose(pose);
  const fs::path path = testing::freshTestDir() / "sphere.png";
  writePngDepth(path, patch, 0.02);
  EXPECT_EQ(pngDepthCameraPath(path), path.parent_path() / "sphere.camera.json");

  std::ifstream in(pngDepthCameraPath(path));
  const nlohmann::json j = nlohmann::json::parse(in);
  const CameraIntrinsics c = sim::defaultCameraIntrinsics();
  EXPECT_EQ(j["width"], 1280);
  EXPECT_EQ(j["height"], 1024);
  EXPECT_EQ(j["K"], nlohmann::json({c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0}));
  const Distortion& d = c.distortion;
  EXPECT_EQ(j["D"], nlohmann::json({d.k1, d.k2, d.p1, d.p2, d.k3}));
  EXPECT_EQ(j["distortion_model"], "plumb_bob");
  EXPECT_EQ(j["depth_unit_mm"], 0.02);
  EXPECT_EQ(j["open3d_depth_scale"], 1000 / 0.02);
  EXPECT_EQ(j["depth"], "z in the camera frame; 0 = no point");
  ASSERT_EQ(j["pose_camera_to_world"].size(), 16u);
  const Eigen::Matrix4d m = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(j["pose_camera_to_world"][4 * r + k], m(r, k));

  const PngDepth png = readPngDepth(path);
  EXPECT_EQ(png.unit_mm, 0.02);
  EXPECT_EQ(png.intrinsics, c);
  EXPECT_EQ(png.camera_to_world.matrix(), m);
}

TEST(PngDepth, AutomaticUnitIsTheSmallestThatFits) {
  const fs::path dir = testing::freshTestDir();
  EXPECT_EQ(writtenUnit(smallPatch(30, 60), dir), 0.001);
  EXPECT_EQ(writtenUnit(smallPatch(30, 65.535f), dir), 0.001);  // exactly 65535 units
  EXPECT_EQ(writtenUnit(smallPatch(30, 65.6f), dir), 0.002);
  EXPECT_EQ(writtenUnit(smallPatch(30, 200), dir), 0.005);
  EXPECT_EQ(writtenUnit(smallPatch(30, 1000), dir), 0.02);
  EXPECT_EQ(writtenUnit(smallPatch(300, 30000), dir), 0.5);
  EXPECT_EQ(writtenUnit(smallPatch(300, 65535), dir), 1.0);
  EXPECT_EQ(writtenUnit(DepthPatch(CameraModel::shared({16, 12, 20, 20, 7.5, 5.5, {}})), dir),
            0.001);
  EXPECT_THROW(writePngDepth(dir / "far.png", smallPatch(300, 70000)), Error);
  EXPECT_FALSE(fs::exists(dir / "far.png"));
}

TEST(PngDepth, ExplicitUnitMustFitTheData) {
  const fs::path dir = testing::freshTestDir();
  const DepthPatch patch = smallPatch(300, 450);
  try {
    writePngDepth(dir / "fine.png", patch, 0.005);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("too small"), std::string::npos) << e.what();
  }
  EXPECT_THROW(writePngDepth(dir / "fine.png", patch, -0.1), Error);
  EXPECT_THROW(writePngDepth(dir / "fine.png", patch, kNaN), Error);
  EXPECT_TRUE(testing::filesIn(dir).empty());

  writePngDepth(dir / "quarter.png", patch, 0.25);
  const PngDepth png = readPngDepth(dir / "quarter.png");
  EXPECT_EQ(png.unit_mm, 0.25);
  EXPECT_EQ(png.depth_mm(5, 5), 450.0f);
  EXPECT_EQ(png.depth_mm(1, 0), 300.0f);
  EXPECT_TRUE(std::isnan(png.depth_mm(0, 0)));
}

TEST(PngDepth, NonPositiveDepthThrows) {
  const fs::path dir = testing::freshTestDir();
  EXPECT_THROW(writePngDepth(dir / "zero.png", smallPatch(300, 0)), Error);
  EXPECT_THROW(writePngDepth(dir / "negative.png", smallPatch(300, -5)), Error);
  EXPECT_THROW(
      writePngDepth(dir / "infinite.png", smallPatch(300, std::numeric_limits<float>::infinity())),
      Error);
  EXPECT_TRUE(testing::filesIn(dir).empty());
}

TEST(PngDepth, ReadErrorsNameTheProblem) {
  const fs::path dir = testing::freshTestDir();
  const auto expectError = [&](const fs::path& png, const std::string& part) {
    try {
      readPngDepth(png);
      ADD_FAILURE() << "no throw for " << png;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectError(dir / "missing.png", "no such file");

  writePngDepth(dir / "d.png", smallPatch(300, 450));
  const fs::path json = pngDepthCameraPath(dir / "d.png");
  std::ifstream in(json);
  const std::string good{std::istreambuf_iterator<char>(in), {}};
  in.close();
  fs::remove(json);
  expectError(dir / "d.png", "cannot open");
  std::ofstream(json) << good.substr(0, good.size() / 2);
  expectError(dir / "d.png", "not valid JSON");
  nlohmann::json j = nlohmann::json::parse(good);
  j["K"][1] = 0.5;
  std::ofstream(json) << j.dump();
  expectError(dir / "d.png", "\"K\"");
  j = nlohmann::json::parse(good);
  j["depth_unit_mm"] = 0;
  std::ofstream(json) << j.dump();
  expectError(dir / "d.png", "depth_unit_mm");
  j = nlohmann::json::parse(good);
  j["width"] = 17;
  std::ofstream(json) << j.dump();
  expectError(dir / "d.png", "17x12");
  std::ofstream(json) << good;
  ASSERT_NO_THROW(readPngDepth(dir / "d.png"));

  // An 8-bit PNG with a valid camera file beside it.
  cv::imwrite((dir / "eight.png").string(), cv::Mat(12, 16, CV_8UC1, cv::Scalar(7)));
  fs::copy_file(json, pngDepthCameraPath(dir / "eight.png"));
  expectError(dir / "eight.png", "16-bit grayscale");
  std::ofstream(dir / "text.png") << "not a png";
  fs::copy_file(json, pngDepthCameraPath(dir / "text.png"));
  expectError(dir / "text.png", "not a PNG file");
}

}  // namespace
}  // namespace gridscan
