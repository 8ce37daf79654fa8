// `gridscan info` and `gridscan export` on a .gsp file, run as a program: the header in words,
// each export read back against the patch, and broken input named on stderr with exit 1.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "pipeline/core/camera_model.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/organized_export.h"
#include "pipeline/io/ply_read.h"
#include "pipeline/io/png_depth.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using testing::runGridscan;
using testing::RunResult;

// A 40x30 patch: a tilted plane with a hole, a pose turned 90 degrees about z, and metadata.
DepthPatch testPatch() {
  CameraIntrinsics c;
  c.width = 40, c.height = 30, c.fx = 50, c.fy = 50, c.cx = 19.5, c.cy = 14.5;
  c.distortion.k1 = -0.01;
  DepthPatch patch(CameraModel::shared(c));
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u)
      if (u < 10 || u > 14 || v < 10 || v > 14) patch.depth()(u, v) = 400.0f + 0.5f * float(u);
  Pose pose = Pose::fromAxisAngle({0, 0, M_PI / 2}, {1, 2, 3});
  patch.setPose(pose);
  patch.metadata() = {.patch_id = 7,
                      .scan_id = 3,
                      .view = 2,
                      .timestamp_ns = 1'800'000'000'123'000'000,
                      .exposure_us = 8000,
                      .pattern = "het:steps=4"};
  return patch;
}

class FileCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::freshTestDir();
    gsp_ = dir_ / "p.gsp";
    writePatchFile(gsp_, patch_);
  }
  fs::path dir_, gsp_;
  DepthPatch patch_ = testPatch();
};

TEST_F(FileCommands, InfoTellsTheHeaderInWords) {
  const RunResult r = runGridscan({"info", gsp_.string()}, dir_ / "info");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_CONTAINS(r.out, gsp_.string() + ": gridscan patch (.gsp version 1), " +
                             std::to_string(fs::file_size(gsp_)) + " bytes");
  EXPECT_CONTAINS(r.out, "size         40x30 pixels, 1175 points (acquisition ratio e = 0.979)");
  EXPECT_CONTAINS(r.out,
                  "camera       fx 50.000, fy 50.000, cx 19.500, cy 14.500 px; distortion "
                  "k1 -0.01, k2 0, p1 0, p2 0, k3 0");
  EXPECT_CONTAINS(r.out,
                  "turned 90.000 deg about (0.0000, 0.0000, 1.0000), camera at (1.000, "
                  "2.000, 3.000) mm");
  EXPECT_CONTAINS(r.out,
                  "acquired     2027-01-15 08:00:00.123 UTC; patch 7, scan 3, view 2, "
                  "exposure 8000 us");
  EXPECT_CONTAINS(r.out, "pattern      het:steps=4");
  EXPECT_CONTAINS(r.out, "channel      depth      float32, ");
  EXPECT_CONTAINS(r.out, "depth        400.000 .. 419.500 mm");
}

TEST_F(FileCommands, ExportsReadBackAsThePatch) {
  for (const char* format : {"ply", "pcd", "png"}) {
    const RunResult r = runGridscan({"export", gsp_.string(), "--format", format}, dir_ / format);
    ASSERT_EQ(r.status, 0) << format << ": " << r.err;
    EXPECT_CONTAINS(r.out, "1175 points -> " + (dir_ / "p.").string() + format);
  }
  EXPECT_EQ(readPly(dir_ / "p.ply").faces.size(), triangleCount(triangulate(patch_)));
  const OrganizedPcd pcd = readOrganizedPcd(dir_ / "p.pcd");
  ASSERT_EQ(pcd.points.width(), 40);
  const Eigen::Vector3f expected = patch_.camera().ray(3, 4) * patch_.depth()(3, 4);
  EXPECT_FLOAT_EQ(pcd.points(3, 4)[2], expected.z());
  EXPECT_FLOAT_EQ(pcd.points(3, 4)[0], expected.x());
  EXPECT_TRUE(std::isnan(pcd.points(12, 12)[0]));
  const PngDepth png = readPngDepth(dir_ / "p.png");
  EXPECT_NEAR(png.depth_mm(39, 29), patch_.depth()(39, 29), png.unit_mm / 2);
  EXPECT_TRUE(std::isnan(png.depth_mm(12, 12)));
  EXPECT_TRUE(fs::exists(dir_ / "p.camera.json"));

  const RunResult named =
      runGridscan({"export", gsp_.string(), "--format", "ply", "-o", (dir_ / "m.ply").string()},
                  dir_ / "named");
  ASSERT_EQ(named.status, 0) << named.err;
  EXPECT_TRUE(fs::exists(dir_ / "m.ply"));
}

TEST_F(FileCommands, BrokenInputIsNamed) {
  const RunResult missing = runGridscan({"info", (dir_ / "none.gsp").string()}, dir_ / "missing");
  EXPECT_EQ(missing.status, 1);
  EXPECT_CONTAINS(missing.err, "gridscan: " + (dir_ / "none.gsp").string());

  // A flipped payload byte: the header still parses, the depth channel's CRC-32 does not match.
  {
    std::fstream f(gsp_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(-3, std::ios::end);
    const char byte = char(f.get());
    f.seekp(-3, std::ios::end);
    f.put(char(~byte));
  }
  const RunResult broken = runGridscan({"info", gsp_.string()}, dir_ / "broken");
  EXPECT_EQ(broken.status, 1);
  EXPECT_CONTAINS(broken.err, "gridscan: " + gsp_.string());
  EXPECT_CONTAINS(broken.err, "checksum mismatch");
  const RunResult exported =
      runGridscan({"export", gsp_.string(), "--format", "pcd"}, dir_ / "broken-export");
  EXPECT_EQ(exported.status, 1);
  EXPECT_FALSE(fs::exists(dir_ / "p.pcd")) << "no half-written export";

  writePatchFile(gsp_, patch_);
  const RunResult over =
      runGridscan({"export", gsp_.string(), "--format", "ply", "-o", gsp_.string()}, dir_ / "over");
  EXPECT_EQ(over.status, 1);
  EXPECT_EQ(over.err, "gridscan: " + gsp_.string() + ": the export would overwrite its input\n");
  const RunResult format = runGridscan({"export", gsp_.string(), "--format", "obj"}, dir_ / "fmt");
  EXPECT_NE(format.status, 0);
  EXPECT_CONTAINS(format.err, "--format");
}

}  // namespace
}  // namespace gridscan
