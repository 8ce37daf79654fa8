// Organized PCD export: the header PCL and Open3D read, the grid kept with NaN holes, the pose.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/io/organized_export.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Rendered once per binary run: the ray table and the render dominate a sanitizer build's time.
const DepthPatch& spherePatch() {
  static const DepthPatch patch =
      sim::renderDepth(sim::SphereOnPlane{}, CameraModel::shared(sim::defaultCameraIntrinsics()));
  return patch;
}

class PcdSphere : public ::testing::Test {
 protected:
  DepthPatch patch = spherePatch();
};

// What PCL's PCDWriter writes for a PointXYZ cloud, and what its reader and Open3D's parse.
constexpr std::string_view kSphereHeader =
    "# .PCD v0.7 - Point Cloud Data file format\n"
    "VERSION 0.7\n"
    "FIELDS x y z\n"
    "SIZE 4 4 4\n"
    "TYPE F F F\n"
    "COUNT 1 1 1\n"
    "WIDTH 1280\n"
    "HEIGHT 1024\n"
    "VIEWPOINT 0 0 0 1 0 0 0\n"
    "POINTS 1310720\n"
    "DATA binary\n";

TEST_F(PcdSphere, HeaderIsExactlyWhatPclExpects) {
  const fs::path path = testing::freshTestDir() / "sphere.pcd";
  writeOrganizedPcd(path, patch);
  const std::string bytes = readBytes(path);
  EXPECT_EQ(bytes.substr(0, kSphereHeader.size()), kSphereHeader);
  EXPECT_EQ(bytes.size(), kSphereHeader.size() + 1280u * 1024u * 12u);
}

TEST_F(PcdSphere, GridRoundTripsWithNaNHoles) {
  const fs::path path = testing::freshTestDir() / "sphere.pcd";
  writeOrganizedPcd(path, patch);
  const OrganizedPcd cloud = readOrganizedPcd(path);
  ASSERT_EQ(cloud.points.width(), 1280);
  ASSERT_EQ(cloud.points.height(), 1024);
  std::size_t valid = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const auto& p = cloud.points(u, v);
      if (!patch.valid(u, v)) {
        EXPECT_TRUE(std::isnan(p[0]) && std::isnan(p[1]) && std::isnan(p[2])) << u << " " << v;
        continue;
      }
      ++valid;
      ASSERT_EQ(Eigen::Vector3f(p[0], p[1], p[2]), patch.point(u, v)) << u << " " << v;
    }
  EXPECT_EQ(valid, patch.validCount());
  EXPECT_TRUE(cloud.viewpoint.rotation.isIdentity(0));
  EXPECT_TRUE(cloud.viewpoint.translation.isZero(0));
}

TEST_F(PcdSphere, ViewpointIsThePose) {
  const Pose pose = Pose::fromAxisAngle({0.3, -2.9, 0.4}, {120.5, -40.25, 1000});
  patch.setPose(pose);
  const fs::path path = testing::freshTestDir() / "posed.pcd";
  writeOrganizedPcd(path, patch);

  const std::string bytes = readBytes(path);
  const std::size_t at = bytes.find("VIEWPOINT ");
  ASSERT_NE(at, std::string::npos);
  std::istringstream line(bytes.substr(at + 10, bytes.find('\n', at) - at - 10));
  double t[3], q[4];
  line >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3];
  ASSERT_TRUE(line);
  EXPECT_EQ(Eigen::Vector3d(t[0], t[1], t[2]), pose.translation);
  EXPECT_GE(q[0], 0.0);
  const Eigen::Matrix3d r = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  EXPECT_LT((r - pose.rotation).cwiseAbs().maxCoeff(), 1e-14);

  const OrganizedPcd cloud = readOrganizedPcd(path);
  EXPECT_LT((cloud.viewpoint.rotation - pose.rotation).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(cloud.viewpoint.translation, pose.translation);
  // Points stay in the camera frame; the viewpoint places them in the world.
  EXPECT_EQ(Eigen::Vector3f(cloud.points(640, 512)[0], cloud.points(640, 512)[1],
                            cloud.points(640, 512)[2]),
            patch.point(640, 512));
}

TEST(PcdRead, RejectsTruncatedAndForeignFiles) {
  const fs::path dir = testing::freshTestDir();
  DepthPatch patch(CameraModel::shared(CameraIntrinsics{16, 12, 20, 20, 7.5, 5.5, {}}));
  patch.depth().fill(300);
  writeOrganizedPcd(dir / "small.pcd", patch);
  const std::string bytes = readBytes(dir / "small.pcd");
  ASSERT_NO_THROW(readOrganizedPcd(dir / "small.pcd"));

  const auto expectThrows = [&](const std::string& name, const std::string& content) {
    writeBytes(dir / name, content);
    EXPECT_THROW(readOrganizedPcd(dir / name), Error) << name;
  };
  expectThrows("truncated.pcd", bytes.substr(0, bytes.size() - 1));
  expectThrows("longer.pcd", bytes + "x");
  expectThrows("no_data.pcd", bytes.substr(0, 40));
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = bytes;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  expectThrows("ascii.pcd", replaced("DATA binary", "DATA ascii"));
  expectThrows("rgb.pcd", replaced("FIELDS x y z", "FIELDS x y z rgb"));
  expectThrows("double.pcd", replaced("SIZE 4 4 4", "SIZE 8 8 8"));
  expectThrows("points.pcd", replaced("POINTS 192", "POINTS 191"));
  // Consistent but enormous: must fail on the file size before allocating.
  expectThrows("huge.pcd", replaced("WIDTH 16\nHEIGHT 12\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 192",
                                    "WIDTH 2000000000\nHEIGHT 2000000000\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                    "POINTS 4000000000000000000"));
  expectThrows("viewpoint.pcd", replaced("VIEWPOINT 0 0 0 1 0 0 0", "VIEWPOINT 0 0 0 2 0 0 0"));
  EXPECT_THROW(readOrganizedPcd(dir / "missing.pcd"), Error);
}

}  // namespace
}  // namespace gridscan
