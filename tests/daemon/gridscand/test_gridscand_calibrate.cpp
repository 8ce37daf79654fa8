// `gridscan calibrate capture` through gridscand on the simulated rig: the board-session scene's
// 12 poses stand on the simulated stage's 12 positions, so `--stage-step 30` presents one pose a
// scan. The capture writes a session and, with --out, solves it as `gridscan calibrate solve` does,
// to within 3 reported sigmas of the simulator's truth in every parameter the honesty test checks
// (tests/calib).
// A capture short of poses says how many more it needs and where; bad options are errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/io/board_session_file.h"
#include "pipeline/io/calibration_file.h"
#include "pipeline/io/frame_set_file.h"
#include "sim/rig_spec.h"
#include "sim/scaled_sensor.h"
#include "tests/calib/rig_errors.h"
#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/cli_run.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

const std::string kBoardScene = "scene = \"board-session:poses=12\"\n";

// `gridscan calibrate capture` of `poses` poses into <dir>/session, one scene pose a stage
// position, and `extra` options.
RunResult capturePoses(const Daemon& daemon, const std::filesystem::path& dir, int poses,
                       std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"calibrate",
                                   "capture",
                                   "--session",
                                   (dir / "session").string(),
                                   "--poses",
                                   std::to_string(poses),
                                   "--no-prompt",
                                   "--stage-step",
                                   "30",
                                   "--endpoint",
                                   daemon.control()};
  args.insert(args.end(), extra.begin(), extra.end());
  return runGridscan(args, dir / "capture");
}

TEST(GridscandCalibrate, CaptureTwelvePosesThenSolveNearTheTruth) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "", 0, true, false, "", kBoardScene);
  ASSERT_TRUE(daemon.ready());
  const auto session = dir / "session";
  const RunResult capture = capturePoses(daemon, dir, 12, {"-o", (dir / "rig.json").string()});
  std::printf("%s", capture.out.c_str());
  ASSERT_EQ(capture.status, 0) << capture.out << capture.err;
  EXPECT_CONTAINS(capture.out, "pose 12 (view_11): board found");
  EXPECT_CONTAINS(capture.out, "good poses: 12 (the solver needs 6, reached)");
  EXPECT_CONTAINS(capture.out,
                  "wrote " + (session / "session.json").string() + ": 12 poses, 12 good");

  // The session is the format docs/calibration.md gives: fringes of both orientations without
  // the white frame, and white.png beside them; the daemon's store keeps none of it.
  const BoardSessionIndex index = readBoardSessionIndex(session);
  EXPECT_EQ(index.board.corners_x, 10);
  EXPECT_EQ(index.board.corners_y, 8);
  ASSERT_EQ(index.views.size(), 12u);
  const BoardViewFrames view = readBoardView(session / "view_00");
  EXPECT_EQ(view.frames.sequence.spec().orientation, FringeOrientation::kBoth);
  EXPECT_EQ(view.frames.sequence.whiteIndex(), -1);
  EXPECT_EQ(view.frames.width(), kSensorWidth);
  client::Client client(daemon.control());
  EXPECT_TRUE(client.list().empty());

  // Solved at the end, with calibrate solve's report and images.
  EXPECT_CONTAINS(capture.out, "solving " + session.string());
  EXPECT_TRUE(std::filesystem::exists(dir / "rig.json.report.txt"));
  for (const char* image : {".residuals.png", ".depth-sigma.png", ".camera-projection-sigma.png",
                            ".projector-projection-sigma.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("rig.json") + image))) << image;
  const RigModel solved = loadRig(dir / "rig.json");
  ASSERT_TRUE(solved.uncertainty);
  const RigModel truth = sim::withSensor(sim::RigSpec(), kSensorWidth, kSensorHeight).model();
  for (const calib::test::ParameterError& e : calib::test::parameterErrors(solved, truth)) {
    std::printf("%-13s error %+.5f, sigma %.5f (%+.2f sigma)\n", e.name, e.error, e.sigma,
                e.error / e.sigma);
    EXPECT_LT(std::abs(e.error / e.sigma), 3)
        << e.name << " is off by " << e.error << ", reported sigma " << e.sigma;
  }
}

TEST(GridscandCalibrate, AShortCaptureSaysHowManyMorePosesAndWhere) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "", 0, true, false, "", kBoardScene);
  ASSERT_TRUE(daemon.ready());
  const auto session = dir / "session";
  const RunResult capture = capturePoses(daemon, dir, 2, {"-o", (dir / "rig.json").string()});
  EXPECT_EQ(capture.status, 1) << capture.out << capture.err;
  EXPECT_CONTAINS(capture.out, "good poses: 2 (the solver needs 6: 4 more)");
  EXPECT_CONTAINS(capture.out, "of the working range 340..460 mm");
  EXPECT_CONTAINS(capture.err, "2 good poses, the solver needs 6: 4 more");
  // Where: the ninths of the image without corners (these two poses already reach all nine) and
  // the part of the working range the corners have not reached.
  EXPECT_CONTAINS(capture.err,
                  "placed where corners are missing (every ninth of the image has "
                  "corners; depth: not yet ");
  // The short session is still written whole, and not solved.
  EXPECT_EQ(readBoardSessionIndex(session).views.size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(dir / "rig.json"));

  // The same directory again is refused rather than mixed with the first capture.
  const RunResult again =
      runGridscan({"calibrate", "capture", "--session", session.string(), "--poses", "1",
                   "--no-prompt", "--endpoint", daemon.control()},
                  dir / "again");
  EXPECT_NE(again.status, 0);
  EXPECT_CONTAINS(again.err, "is not empty; a capture writes a new session directory");
}

// start_deg turns a stage; without one it is the request's error, as views > 1 is.
TEST(GridscandCalibrate, AStartAngleNeedsAStage) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "[devices]\nstage = \"\"\n");
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  client::ScanOptions scan;
  scan.start_deg = 30;
  EXPECT_CONTAINS(errorOf([&] { client.scan(scan); }),
                  "scan: 'start_deg' 30 needs a stage, and this rig has none (devices.stage)");
}

TEST(GridscandCalibrate, BadCaptureOptionsAreErrors) {
  const auto dir = freshTestDir();
  struct Case {
    std::vector<std::string> args;
    const char* expect;
  };
  for (const Case& c : {
           Case{{"--no-prompt"}, "--no-prompt needs --poses N"},
           Case{{"--poses", "1", "--no-prompt", "--board", "10x8"},
                "--board \"10x8\": expected INNER_XxINNER_Y:SQUARE_MM"},
           Case{{"--poses", "1", "--no-prompt", "--board", "1x8:10"},
                "the inner corners must be whole numbers 2..1000"},
           Case{{"--poses", "1", "--no-prompt", "--range", "460:340"},
                "--range \"460:340\": expected 0 < NEAR_MM < FAR_MM"},
       }) {
    std::vector<std::string> args{"calibrate",          "capture",    "--session",
                                  (dir / "s").string(), "--endpoint", "ipc:///nonexistent/control"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const RunResult r = runGridscan(args, dir / "bad");
    EXPECT_NE(r.status, 0);
    EXPECT_CONTAINS(r.err, c.expect);
    EXPECT_FALSE(std::filesystem::exists(dir / "s")) << "a bad option must write nothing";
  }
}

}  // namespace
}  // namespace gridscan::testing
