// The `gridscan` command line, run as a program: `sim render` writes a frame set that `decode`
// reads back into a patch, and broken input exits non-zero with a message naming the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/frame_set_file.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/ply_read.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_environment.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

using testing::runGridscan;
using testing::RunResult;
using testing::slurp;

// A failed command: exit 1, one "gridscan: ..." line on stderr naming `file` and `part`, no crash.
void expectFailure(const RunResult& run, const std::string& file, const std::string& part) {
  EXPECT_EQ(run.status, 1) << run.err;
  EXPECT_EQ(run.err.rfind("gridscan: ", 0), 0u) << run.err;
  EXPECT_CONTAINS(run.err, file);
  EXPECT_CONTAINS(run.err, part);
  EXPECT_EQ(run.err.find("terminate"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("unexpected"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("Sanitizer"), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("runtime error"), std::string::npos) << run.err;
}

class Cli : public ::testing::Test {
 protected:
  // Per process: ctest runs each test in its own process, two at a time.
  static fs::path base() { return testing::tmpDir() / ("cli-" + std::to_string(::getpid())); }
  static fs::path frames() { return base() / "plane"; }

  // One render per process: the plane, the default rig, gamma pre-compensated.
  static void SetUpTestSuite() {
    fs::remove_all(base());
    render_ = runGridscan({"sim", "render", "--scene", "plane", "--patterns", "het:gamma=2.2",
                           "--out", frames().string()},
                          base() / "render-log");
  }
  // Kept when a test failed, to look at.
  static void TearDownTestSuite() {
    if (!::testing::UnitTest::GetInstance()->current_test_suite()->Failed()) fs::remove_all(base());
  }

  void SetUp() override {
    ASSERT_EQ(render_.status, 0) << render_.out << render_.err;
    dir = base() / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir);
    fs::create_directories(dir);
  }

  // A copy of the rendered frame set to break.
  fs::path copyFrames() const {
    const fs::path copy = dir / "frames";
    fs::copy(frames(), copy);
    return copy;
  }

  static RunResult render_;
  fs::path dir;
};

RunResult Cli::render_;

TEST_F(Cli, SimRenderWritesADecodableFrameSet) {
  EXPECT_CONTAINS(render_.out, "12 patterns");
  EXPECT_EQ(render_.err, "");
  for (const char* name : {"frames.json", "frame_00.png", "frame_11.png", "rig.json", "render.json",
                           "truth_depth.gsp", "truth_mask.png"})
    EXPECT_TRUE(fs::is_regular_file(frames() / name)) << name;
  const FrameSet set = readFrameSet(frames());
  EXPECT_EQ(set.sequence.spec().gamma, 2.2);
  EXPECT_EQ(set.bit_depth, 8);
  EXPECT_EQ(set.width(), 1280);
  EXPECT_EQ(set.height(), 1024);
  // Nothing staged is left beside it.
  for (const auto& entry : fs::directory_iterator(base()))
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
}

TEST_F(Cli, DemoScansThePartThroughTheSimulatedDevices) {
  const fs::path out = dir / "demo";
  const RunResult run = runGridscan({"demo", "--out", out.string()}, dir / "demo-log");
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_EQ(run.err, "");
  EXPECT_CONTAINS(run.out, "devices      projector sim, camera sim, on a virtual rig");
  EXPECT_CONTAINS(run.out, "depth error");
  EXPECT_CONTAINS(run.out, "capture");
  // The capture filled in the metadata, and the patch holds the part (the truth has e = 0.93).
  const DepthPatch patch = readPatchFile(out / "part.gsp");
  EXPECT_EQ(patch.metadata().pattern.rfind("het:", 0), 0u) << patch.metadata().pattern;
  EXPECT_GT(patch.metadata().timestamp_ns, 0);
  EXPECT_EQ(patch.metadata().exposure_us, 10000);
  EXPECT_GT(patch.acquisitionRatio(), 0.9);
  EXPECT_FALSE(readPly(out / "part.ply").faces.empty());
}

TEST_F(Cli, DecodeWritesThePatch) {
  const fs::path gsp = dir / "plane.gsp";
  const RunResult run =
      runGridscan({"decode", frames().string(), "--calib", (frames() / "rig.json").string(), "-o",
                   gsp.string(), "--threads", "2"},
                  dir / "log");
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  EXPECT_EQ(run.err, "");
  EXPECT_CONTAINS(run.out, "acquisition ratio");
  EXPECT_CONTAINS(run.out, "low modulation");
  EXPECT_CONTAINS(run.out, "time");
  EXPECT_FALSE(fs::exists(dir / "plane.ply"));  // no mesh unless asked for

  const DepthPatch patch = readPatchFile(gsp);
  const DepthPatch truth = readPatchFile(frames() / "truth_depth.gsp");
  ASSERT_EQ(patch.width(), truth.width());
  ASSERT_EQ(patch.height(), truth.height());
  EXPECT_EQ(patch.metadata().pattern, readFrameSet(frames()).sequence.text());
  // The plane fills the view: most pixels decode, and close to the truth.
  std::size_t both = 0;
  double sum2 = 0;
  for (std::size_t i = 0; i < patch.depth().size(); ++i)
    if (!std::isnan(patch.depth()[i]) && !std::isnan(truth.depth()[i])) {
      ++both;
      const double e = double(patch.depth()[i]) - double(truth.depth()[i]);
      sum2 += e * e;
    }
  EXPECT_GT(double(both), 0.9 * double(truth.validCount()));
  ASSERT_GT(both, 0u);
  EXPECT_LT(std::sqrt(sum2 / double(both)), 0.1);  // mm
}

TEST_F(Cli, DecodeWritesTheGridMeshWhenAsked) {
  const fs::path gsp = dir / "meshed.gsp", ply = dir / "meshed.ply";
  const RunResult run =
      runGridscan({"decode", frames().string(), "--calib", (frames() / "rig.json").string(), "-o",
                   gsp.string(), "--ply", ply.string()},
                  dir / "log_ply");
  ASSERT_EQ(run.status, 0) << run.out << run.err;
  // The PLY is the grid triangulation of the patch the .gsp holds (float depth, stored exactly).
  const DepthPatch patch = readPatchFile(gsp);
  const GridMesh mesh = expand(triangulate(patch));
  const PlyData data = readPly(ply);
  ASSERT_GT(mesh.triangles.size(), 0u);
  EXPECT_EQ(data.faces.size(), mesh.triangles.size());
  EXPECT_CONTAINS(run.out, std::to_string(mesh.triangles.size()) + " triangles");
  EXPECT_CONTAINS(run.out, "triangulate");
  ASSERT_FALSE(data.vertices.empty());
  const std::array<std::uint32_t, 3>& face = data.faces.front();
  const auto& t = mesh.triangles.front();
  // Vertices are the used pixels in ascending order: the first face's points are the patch's.
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3f p = patch.point(int(t[k] % std::uint32_t(patch.width())),
                                          int(t[k] / std::uint32_t(patch.width())));
    EXPECT_EQ(data.vertices[face[std::size_t(k)]], p) << k;
  }
}

TEST_F(Cli, BrokenFrameSetsFailClearly) {
  const std::string calib = (frames() / "rig.json").string();
  const fs::path gsp = dir / "out.gsp";
  auto decode = [&](const fs::path& from, const std::string& log) {
    return runGridscan({"decode", from.string(), "--calib", calib, "-o", gsp.string()}, dir / log);
  };

  expectFailure(decode(dir / "nowhere", "missing"), (dir / "nowhere").string(), "no such");

  fs::path broken = copyFrames();
  fs::remove(broken / "frame_07.png");
  expectFailure(decode(broken, "png"), (broken / "frame_07.png").string(), "missing");

  fs::remove_all(broken);
  broken = copyFrames();
  {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(slurp(broken / "frames.json"));
    j["frames"].erase(3);
    std::ofstream(broken / "frames.json") << j.dump();
  }
  expectFailure(decode(broken, "json"), (broken / "frames.json").string(), "11 frames listed");

  fs::remove_all(broken);
  broken = copyFrames();
  fs::copy_file(broken / "frame_02.png", broken / "frame_03.png",
                fs::copy_options::overwrite_existing);
  expectFailure(decode(broken, "crc"), (broken / "frame_03.png").string(), "CRC-32");
  EXPECT_FALSE(fs::exists(gsp));  // nothing written on failure
}

TEST_F(Cli, BadCalibrationOrOptionsFailClearly) {
  const fs::path gsp = dir / "out.gsp";
  const fs::path calib = dir / "rig.json";
  std::ofstream(calib) << "{\"format\": \"gridscan-rig\", \"version\": 1}";
  expectFailure(
      runGridscan({"decode", frames().string(), "--calib", calib.string(), "-o", gsp.string()},
                  dir / "calib"),
      calib.string(), "missing");
  // A calibration file that does not exist.
  const RunResult run = runGridscan(
      {"decode", frames().string(), "--calib", (dir / "none.json").string(), "-o", gsp.string()},
      dir / "nocalib");
  expectFailure(run, (dir / "none.json").string(), "cannot open");
  // A rig whose camera is not the frames' size: both files are named.
  {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(slurp(frames() / "rig.json"));
    j["camera"]["width"] = 640;
    std::ofstream(dir / "small.json") << j.dump(2);
  }
  const RunResult small = runGridscan(
      {"decode", frames().string(), "--calib", (dir / "small.json").string(), "-o", gsp.string()},
      dir / "small");
  expectFailure(small, (dir / "small.json").string(), "1280x1024");
  EXPECT_CONTAINS(small.err, frames().string());
  // `sim render` names the bad option; a missing required option is a usage error.
  expectFailure(runGridscan({"sim", "render", "--scene", "teapot", "--out", (dir / "x").string()},
                            dir / "scene"),
                "--scene", "unknown scene \"teapot\"");
  const RunResult usage = runGridscan({"decode", frames().string()}, dir / "usage");
  EXPECT_NE(usage.status, 0);
  EXPECT_CONTAINS(usage.err, "--calib");
  EXPECT_FALSE(fs::exists(gsp));
}

}  // namespace
}  // namespace gridscan
