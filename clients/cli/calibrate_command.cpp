// `gridscan calibrate solve FRAMES_DIR -o rig.json`: a board capture session on disk
// (pipeline/io/board_session_file.h) to a calibrated gridscan-rig file with its uncertainty, a line
// per solver iteration, and the text report printed and written beside the output
// (<output>.report.txt), with the residual, depth-uncertainty and projection-uncertainty images
// (calib/report_images.h) as <output>.residuals.png, <output>.depth-sigma.png,
// <output>.camera-projection-sigma.png and <output>.projector-projection-sigma.png. `calibrate
// capture` is in calibrate_capture.cpp.
#include <cstdio>
#include <filesystem>
#include <string>

#include "calib/board_observation.h"
#include "calib/calibration_report.h"
#include "calib/report_images.h"
#include "calib/rig_calibration.h"
#include "clients/cli/calibrate_solve.h"
#include "clients/cli/commands.h"
#include "pipeline/core/error.h"
#include "pipeline/io/board_session_file.h"
#include "pipeline/io/calibration_file.h"
#include "pipeline/io/file_io.h"

namespace gridscan::cli {

void solveSession(const SolveOptions& o) {
  const BoardSessionIndex index = readBoardSessionIndex(o.session);
  std::vector<calib::BoardObservation> views;
  int camera_width = 0, camera_height = 0, projector_width = 0, projector_height = 0;
  for (const std::string& name : index.views) {
    const BoardViewFrames view = readBoardView(o.session / name);
    const int w = view.frames.width(), h = view.frames.height();
    const PatternSpec& spec = view.frames.sequence.spec();
    if (views.empty()) {
      camera_width = w, camera_height = h;
      projector_width = spec.width, projector_height = spec.height;
    } else if (w != camera_width || h != camera_height || spec.width != projector_width ||
               spec.height != projector_height) {
      throw Error((o.session / name).string() + ": frames of " + std::to_string(w) + "x" +
                  std::to_string(h) + " for a " + std::to_string(spec.width) + "x" +
                  std::to_string(spec.height) + " projector, the first view's are " +
                  std::to_string(camera_width) + "x" + std::to_string(camera_height) + " for " +
                  std::to_string(projector_width) + "x" + std::to_string(projector_height));
    }
    views.push_back(calib::observeBoard(name, view.frames, view.white, index.board));
    const calib::BoardObservation& v = views.back();
    if (v.found)
      std::printf("%s: board found, %zu corners with a projector pixel, %zu rejected\n",
                  name.c_str(), v.corner.size(), v.rejected.size());
    else
      std::printf("%s: %s\n", name.c_str(), v.problem.c_str());
    std::fflush(stdout);
  }
  calib::CalibrationOptions options;
  options.working_distance_mm = o.working_distance_mm;
  if (!o.quiet)
    options.progress = [](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    };
  const calib::CalibrationResult result = calib::calibrateRig(
      views, camera_width, camera_height, projector_width, projector_height, options);
  const std::string report = calib::calibrationReport(result, views);
  if (o.out.has_parent_path()) std::filesystem::create_directories(o.out.parent_path());
  saveRig(o.out, result.rig);
  std::filesystem::path report_path = o.out;
  report_path += ".report.txt";
  writeFileAtomically(report_path, report);
  std::filesystem::path residuals = o.out, uncertainty = o.out, camera = o.out, projector = o.out;
  residuals += ".residuals.png";
  uncertainty += ".depth-sigma.png";
  camera += ".camera-projection-sigma.png";
  projector += ".projector-projection-sigma.png";
  calib::writeResidualImage(residuals, result, index.board.corners_x * index.board.corners_y);
  calib::writeUncertaintyImage(uncertainty, result);
  calib::writeProjectionImage(camera, result, calib::ProjectionDevice::kCamera);
  calib::writeProjectionImage(projector, result, calib::ProjectionDevice::kProjector);
  std::printf("\n%s\nwrote %s, %s, %s, %s, %s and %s\n", report.c_str(), o.out.c_str(),
              report_path.c_str(), residuals.c_str(), uncertainty.c_str(), camera.c_str(),
              projector.c_str());
}

void addCalibrateCommand(CLI::App& app) {
  auto* calibrate = app.add_subcommand("calibrate", "Calibrate the rig from board views");
  calibrate->require_subcommand(1);
  auto* solve = calibrate->add_subcommand(
      "solve", "Solve a board capture session on disk (gridscan sim render --session makes one)");
  static SolveOptions options;
  solve->add_option("FRAMES_DIR", options.session, "The session directory (session.json)")
      ->required();
  solve->add_option("-o,--out", options.out, "The rig file to write")->capture_default_str();
  solve
      ->add_option("--working-distance-mm", options.working_distance_mm,
                   "Where the depth uncertainty is evaluated (0: the median board distance)")
      ->check(CLI::NonNegativeNumber);
  solve->add_flag("--quiet", options.quiet, "No line per solver iteration");
  solve->callback([] { solveSession(options); });
  addCalibrateCaptureCommand(*calibrate);
}

}  // namespace gridscan::cli
