// `gridscan calibrate capture --session DIR`: a guided board capture through gridscand. Each pose
// is one recorded one-view scan of the daemon's pattern with both fringe orientations and a white
// frame (white=1), pulled into DIR/view_NN as docs/calibration.md's board session asks, the board
// detected on its white frame at once and the capture's coverage said: poses good so far, the
// ninths of the image without a corner, and the depths the corners spanned against the working
// range. At the end session.json is written; a capture short of the solver's poses says how many
// more it needs and where, and one with enough is solved when --out names a rig file.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "calib/board_observation.h"
#include "calib/rig_calibration.h"
#include "clients/cli/calibrate_solve.h"
#include "clients/cli/commands.h"
#include "clients/cli/daemon_endpoint.h"
#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"
#include "pipeline/io/board_session_file.h"

namespace gridscan::cli {
namespace {

namespace fs = std::filesystem;

struct CaptureOptions {
  fs::path session;
  int poses = 0;  // 0: until q
  std::string board = "10x8:10";
  bool no_prompt = false;
  double stage_step_deg = 0;
  std::string range = "340:460";
  fs::path out;  // empty: no solve at the end
  DaemonOptions daemon;
};

double parseNumber(const std::string& option, const std::string& text, const std::string& whole,
                   const char* form) {
  double out = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(out))
    throw Error(option + " \"" + whole + "\": expected " + form);
  return out;
}

// "10x8:10": inner corners along a row, along a column, and the square in mm.
BoardGeometry parseBoard(const std::string& text) {
  const char* form = "INNER_XxINNER_Y:SQUARE_MM, e.g. 10x8:10";
  const std::size_t x = text.find('x'), colon = text.find(':');
  if (x == std::string::npos || colon == std::string::npos || colon < x)
    throw Error("--board \"" + text + "\": expected " + form);
  BoardGeometry board;
  const double cx = parseNumber("--board", text.substr(0, x), text, form);
  const double cy = parseNumber("--board", text.substr(x + 1, colon - x - 1), text, form);
  board.square_mm = parseNumber("--board", text.substr(colon + 1), text, form);
  if (cx != std::floor(cx) || cy != std::floor(cy) || cx < 2 || cy < 2 || cx > 1000 || cy > 1000)
    throw Error("--board \"" + text + "\": the inner corners must be whole numbers 2..1000");
  if (!(board.square_mm > 0))
    throw Error("--board \"" + text + "\": the square must be more than 0 mm");
  board.corners_x = int(cx), board.corners_y = int(cy);
  return board;
}

struct DepthRange {
  double near = std::numeric_limits<double>::infinity();
  double far = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(near <= far); }
  void add(double z) { near = std::min(near, z), far = std::max(far, z); }
};

DepthRange parseRange(const std::string& text) {
  const char* form = "NEAR_MM:FAR_MM, e.g. 340:460";
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos) throw Error("--range \"" + text + "\": expected " + form);
  DepthRange range;
  range.near = parseNumber("--range", text.substr(0, colon), text, form);
  range.far = parseNumber("--range", text.substr(colon + 1), text, form);
  if (!(range.near > 0 && range.far > range.near))
    throw Error("--range \"" + text + "\": expected 0 < NEAR_MM < FAR_MM");
  return range;
}

std::string mm(double value) {
  return formatNumber(std::round(value));
}

// The parts of `working` that `covered` leaves out, in words.
std::string uncoveredDepth(const DepthRange& covered, const DepthRange& working) {
  if (covered.empty()) return "no depth yet";
  std::string out;
  if (covered.near > working.near) out = mm(working.near) + ".." + mm(covered.near);
  if (covered.far < working.far)
    out += (out.empty() ? "" : " and ") + mm(covered.far) + ".." + mm(working.far);
  return out.empty() ? "the whole working range is covered" : "not yet " + out + " mm";
}

// The daemon's pattern with both orientations and the white frame; its gamma stays the config's.
PatternSequence captureSequence(client::Client& daemon) {
  PatternSpec spec = PatternSequence::parse(daemon.devices()["pattern"].get<std::string>()).spec();
  spec.orientation = FringeOrientation::kBoth;
  spec.white = true;
  return PatternSequence(spec);
}

// A new directory, or an empty one: a capture never mixes its views with another's.
void prepareSession(const fs::path& dir) {
  if (fs::exists(dir)) {
    if (!fs::is_directory(dir)) throw Error(dir.string() + ": exists and is not a directory");
    if (!fs::is_empty(dir))
      throw Error(dir.string() + ": is not empty; a capture writes a new session directory");
  }
  fs::create_directories(dir);
}

// Runs one recorded one-view scan and waits for it; the stored patch's id.
std::uint64_t scanPose(client::Client& daemon, const PatternSequence& sequence, int pose,
                       const CaptureOptions& o) {
  client::ScanOptions scan;
  scan.views = 1;
  scan.record = true;
  scan.sequence = sequence.text();
  if (o.stage_step_deg > 0) scan.start_deg = std::fmod(pose * o.stage_step_deg, 360.0);
  const std::uint64_t id = daemon.scan(scan);
  for (;;) {
    const nlohmann::json status = daemon.status();
    if (status["scan"].is_null() || status["scan"]["id"] != id) {
      const std::vector<nlohmann::json> patches = daemon.list(id);
      if (patches.empty())
        throw Error("scan " + std::to_string(id) +
                    " stored no view: " + status["last_error"].dump());
      return patches.front()["id"];
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

class Capture {
 public:
  Capture(const CaptureOptions& o, BoardGeometry board, DepthRange working)
      : o_(o), board_(board), working_(working) {}

  void pose(client::Client& daemon, const PatternSequence& sequence, int pose) {
    char name[32];
    std::snprintf(name, sizeof name, "view_%02d", pose);
    const std::uint64_t id = scanPose(daemon, sequence, pose, o_);
    const FrameSet recorded = daemon.getFrames(id);
    const DepthPatch patch = daemon.get(id);
    // The session holds the pose; the daemon's store need not keep its frames too.
    daemon.remove(id);
    const int white_index = recorded.sequence.whiteIndex();
    if (white_index < 0 || white_index >= int(recorded.frames.size()))
      throw Error("patch " + std::to_string(id) + ": its frame set \"" + recorded.sequence.text() +
                  "\" has no white frame");
    FrameSet fringes = recorded;
    const FrameImage white = recorded.frames[std::size_t(white_index)];
    fringes.frames.erase(fringes.frames.begin() + white_index);
    fringes.sequence = recorded.sequence.withoutWhite();
    fringes.metadata.pattern = fringes.sequence.text();
    writeBoardView(o_.session / name, fringes, white);
    views_.push_back(name);
    width_ = fringes.width(), height_ = fringes.height();

    const calib::BoardObservation seen = calib::observeBoard(name, fringes, white, board_);
    std::printf("pose %d (%s): ", pose + 1, name);
    if (!seen.found) {
      std::printf("board not found: %s\n", seen.problem.c_str());
    } else if (int(seen.corner.size()) < calib::kMinimumCorners) {
      std::printf("board found, but only %zu corners with a projector pixel (needs %d)%s%s\n",
                  seen.corner.size(), calib::kMinimumCorners, seen.rejected.empty() ? "" : "; ",
                  seen.rejected.empty() ? "" : seen.rejected.front().c_str());
    } else {
      DepthRange here;
      for (const Eigen::Vector2d& c : seen.camera) {
        const int u = int(std::lround(c.x())), v = int(std::lround(c.y()));
        if (u >= 0 && v >= 0 && u < patch.width() && v < patch.height() && patch.valid(u, v))
          here.add(patch.depth()(u, v));
      }
      std::printf("board found, %zu corners with a projector pixel, %zu rejected; good",
                  seen.corner.size(), seen.rejected.size());
      if (!here.empty()) {
        std::printf(", at %s..%s mm", mm(here.near).c_str(), mm(here.far).c_str());
        covered_.add(here.near), covered_.add(here.far);
      }
      std::printf("\n");
      good_.push_back(seen);
    }
    say();
  }

  // Writes session.json; false when the session is short of the solver's poses.
  bool finish() {
    if (views_.empty()) throw Error(o_.session.string() + ": no pose was captured");
    writeBoardSessionIndex(o_.session, {board_, views_});
    std::printf("wrote %s: %zu poses, %zu good\n", (o_.session / "session.json").c_str(),
                views_.size(), good_.size());
    const int more = calib::kMinimumViews - int(good_.size());
    if (more <= 0) {
      if (o_.out.empty())
        std::printf("enough good poses for gridscan calibrate solve %s\n", o_.session.c_str());
      return true;
    }
    std::fprintf(
        stderr,
        "gridscan: calibrate capture: %zu good poses, the solver needs %d: %d more, tilted "
        "differently and placed where corners are missing (%s; depth: %s)\n",
        good_.size(), calib::kMinimumViews, more,
        calib::uncoveredRegions(good_, width_, height_).c_str(),
        uncoveredDepth(covered_, working_).c_str());
    return false;
  }

 private:
  void say() const {
    const int more = calib::kMinimumViews - int(good_.size());
    std::printf("  good poses: %zu (the solver needs %d%s)\n", good_.size(), calib::kMinimumViews,
                more > 0 ? (": " + std::to_string(more) + " more").c_str() : ", reached");
    std::printf("  image: %s\n", calib::uncoveredRegions(good_, width_, height_).c_str());
    std::printf("  depth: %s of the working range %s..%s mm; %s\n",
                covered_.empty()
                    ? "none"
                    : ("corners at " + mm(covered_.near) + ".." + mm(covered_.far) + " mm").c_str(),
                mm(working_.near).c_str(), mm(working_.far).c_str(),
                uncoveredDepth(covered_, working_).c_str());
    std::fflush(stdout);
  }

  const CaptureOptions& o_;
  BoardGeometry board_;
  DepthRange working_;
  std::vector<std::string> views_;
  std::vector<calib::BoardObservation> good_;
  DepthRange covered_;
  int width_ = 0, height_ = 0;
};

// Enter: capture; q (or the end of the input): finish.
bool promptForPose(int pose) {
  std::printf("pose %d: place the board, hold it still, then Enter to capture (q to finish) ",
              pose + 1);
  std::fflush(stdout);
  std::string line;
  if (!std::getline(std::cin, line)) return false;
  return line != "q" && line != "Q";
}

int runCapture(const CaptureOptions& o) {
  if (o.no_prompt && o.poses == 0)
    throw Error("--no-prompt needs --poses N: without prompts nothing else ends the capture");
  const BoardGeometry board = parseBoard(o.board);
  const DepthRange working = parseRange(o.range);
  client::Client daemon = connectTo(o.daemon);
  const PatternSequence sequence = captureSequence(daemon);
  prepareSession(o.session);
  std::printf(
      "capturing a %dx%d-corner board of %s mm squares into %s with %s (%d frames a pose)\n",
      board.corners_x, board.corners_y, formatNumber(board.square_mm).c_str(), o.session.c_str(),
      sequence.text().c_str(), sequence.count());
  Capture capture(o, board, working);
  for (int pose = 0; o.poses == 0 || pose < o.poses; ++pose) {
    if (!o.no_prompt && !promptForPose(pose)) break;
    capture.pose(daemon, sequence, pose);
  }
  if (!capture.finish()) return 1;
  if (!o.out.empty()) {
    std::printf("solving %s\n", o.session.c_str());
    solveSession({.session = o.session, .out = o.out});
  }
  return 0;
}

}  // namespace

void addCalibrateCaptureCommand(CLI::App& calibrate) {
  auto* capture = calibrate.add_subcommand(
      "capture",
      "Capture a board session through gridscand, guided: after each pose, whether the board was "
      "found and what is still uncovered");
  static CaptureOptions options;
  capture->add_option("--session", options.session, "The new session directory")->required();
  capture
      ->add_option("--poses", options.poses,
                   "Poses to capture (default: until q at the prompt); needed with --no-prompt")
      ->check(CLI::Range(1, 1000));
  capture
      ->add_option("--board", options.board,
                   "The board: inner corners along a row x along a column : square in mm")
      ->capture_default_str();
  capture->add_flag("--no-prompt", options.no_prompt,
                    "Capture each pose at once, without waiting for Enter (scripts, tests)");
  capture
      ->add_option("--stage-step", options.stage_step_deg,
                   "Turn the daemon's stage by this many degrees between poses (a board on the "
                   "turntable; default 0: the stage stays at 0)")
      ->check(CLI::Range(0.0, 360.0));
  capture
      ->add_option("--range", options.range,
                   "The working depth range, near:far in mm, that the poses should cover")
      ->capture_default_str();
  capture->add_option("-o,--out", options.out,
                      "Solve the session at the end, when it has enough good poses, into this rig "
                      "file, with calibrate solve's report and images beside it");
  addEndpointOptions(capture, options.daemon);
  capture->callback([] {
    if (const int status = runCapture(options); status != 0) throw CLI::RuntimeError(status);
  });
}

}  // namespace gridscan::cli
