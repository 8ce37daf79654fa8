// `gridscan process` run as a program on a folder of .gsp patches: three views of a plane (a
// table) from cameras tilted apart, which ICP must refuse to align (a plane lets the pose slide)
// and which are merged at their poses into one mesh whose PLY is read back; and the folders it
// must refuse, or skip from with a report, leaving no mesh behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/io/gsp_file.h"
#include "pipeline/io/ply_read.h"
#include "pipeline/merge/merged_mesh.h"
#include "pipeline/merge/overlap_removal.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/plane_views.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;
using testing::planeView;
using testing::runGridscan;
using testing::RunResult;

class ProcessCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::freshTestDir();
    scan_ = dir_ / "scan";
    fs::create_directories(scan_);
    for (int view = 0; view < 3; ++view)
      writePatchFile(scan_ / ("view" + std::to_string(view) + ".gsp"), planeView(view));
  }
  RunResult process(std::vector<std::string> args, const std::string& log) {
    args.insert(args.begin(), "process");
    return runGridscan(args, dir_ / log);
  }
  fs::path dir_, scan_;
};

TEST_F(ProcessCommand, MergesAFolderIntoTheMeshTheLibraryMakes) {
  const fs::path out = dir_ / "merged.ply";
  const RunResult r = process({scan_.string(), "-o", out.string(), "--threads", "2"}, "ok");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_CONTAINS(r.out, "gridscan process: 3 views of scan 5");
  EXPECT_CONTAINS(r.out, "  read         3 patches");
  // A plane leaves ICP a sliding pose: the pair fails as degenerate, and the views stay at their
  // guesses, which here are exact, so the mesh is the library's from the patches as written.
  EXPECT_CONTAINS(r.out, "  align        view 1 to 0: degenerate");
  EXPECT_CONTAINS(r.out, "kept its guess");
  EXPECT_CONTAINS(r.out, "  align        0 of 2 consecutive pairs converged");
  EXPECT_CONTAINS(r.out, "; the views keep the chain's poses");
  EXPECT_CONTAINS(r.out, "  overlaps     ");
  EXPECT_CONTAINS(r.out, "  merge        ");
  EXPECT_CONTAINS(r.out, "  wrote        " + out.string());
  EXPECT_CONTAINS(r.out, "peak memory");

  std::vector<DepthPatch> patches;
  for (int view = 0; view < 3; ++view) patches.push_back(planeView(view));
  removeOverlaps(patches);
  const MergedMesh mesh = mergePatches(patches);
  const PlyData ply = readPly(out);
  EXPECT_EQ(ply.vertices.size(), mesh.vertices);
  EXPECT_EQ(ply.faces.size(), mesh.triangles);
  // One table: the views overlap, so the mesh has far fewer points than the three views.
  EXPECT_LT(mesh.vertices, 2 * std::size_t(160 * 120));
  for (const Eigen::Vector3f& p : ply.vertices) ASSERT_NEAR(p.z(), 0.0f, 1e-3f);
}

TEST_F(ProcessCommand, RefusesWhatItCannotMergeAndWritesNothing) {
  const fs::path out = dir_ / "merged.ply";
  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  RunResult r = process({empty.string(), "-o", out.string()}, "empty");
  EXPECT_EQ(r.status, 1);
  EXPECT_CONTAINS(r.err, empty.string() + ": no .gsp patches in it");

  const fs::path mixed = dir_ / "mixed";
  fs::create_directories(mixed);
  writePatchFile(mixed / "a.gsp", planeView(0, 5));
  writePatchFile(mixed / "b.gsp", planeView(1, 6));
  r = process({mixed.string(), "-o", out.string()}, "mixed");
  EXPECT_EQ(r.status, 1);
  EXPECT_CONTAINS(r.err, "is of scan 6");
  EXPECT_CONTAINS(r.err, "process one scan's patches at a time");

  const fs::path twice = dir_ / "twice";
  fs::create_directories(twice);
  writePatchFile(twice / "a.gsp", planeView(1));
  writePatchFile(twice / "b.gsp", planeView(1));
  r = process({twice.string(), "-o", out.string()}, "twice");
  EXPECT_EQ(r.status, 1);
  EXPECT_CONTAINS(r.err, "are both view 1");

  const fs::path unplaced = dir_ / "unplaced";
  fs::create_directories(unplaced);
  for (int view = 0; view < 2; ++view) {
    DepthPatch p = planeView(view);
    p.setPose(Pose::identity());
    writePatchFile(unplaced / ("v" + std::to_string(view) + ".gsp"), p);
  }
  r = process({unplaced.string(), "-o", out.string()}, "unplaced");
  EXPECT_EQ(r.status, 1);
  EXPECT_CONTAINS(r.err, "all have the same pose: they carry no pose guesses");

  // A broken patch stops the run, naming it, unless skipped, which is reported.
  std::ofstream(scan_ / "view3.gsp", std::ios::binary) << "GSP1 but not a patch";
  r = process({scan_.string(), "-o", out.string()}, "broken");
  EXPECT_EQ(r.status, 1);
  EXPECT_CONTAINS(r.err, (scan_ / "view3.gsp").string());
  EXPECT_FALSE(fs::exists(out));

  r = process({scan_.string(), "-o", out.string(), "--skip-bad"}, "skipped");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_CONTAINS(r.out, "  skipped      " + (scan_ / "view3.gsp").string());
  EXPECT_CONTAINS(r.out, "3 views of scan 5");
  EXPECT_TRUE(fs::exists(out));

  fs::remove(scan_ / "view1.gsp");
  fs::remove(scan_ / "view3.gsp");
  r = process({scan_.string(), "-o", out.string()}, "missing");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_CONTAINS(r.out, "  missing      view 1: merged without it");
}

}  // namespace
}  // namespace gridscan
