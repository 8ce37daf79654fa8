// Rig calibration: camera and projector intrinsics with distortion, the camera-to-projector
// extrinsics and every board pose, by a joint bundle adjustment in Ceres over the board views'
// corners, started from OpenCV's calibrateCamera per device; with a robust loss, a residual
// report per view and per corner, and uncertainties from ceres::Covariance.
//
// The model. A camera corner is the board point projected through the camera. A projector corner
// was read off the phase at the camera corner's pixel, so it belongs to the board point that pixel
// sees, not to the exact corner: the camera ray through the observed pixel meets the board plane,
// and that point is projected through the projector. The error of the camera corner then stays in
// the camera residual alone instead of appearing in both. Each device's residuals are weighted by
// its noise, estimated from the residuals themselves, so the covariance is in honest units.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calib/board_observation.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/rig_model.h"

namespace gridscan::calib {

struct CalibrationOptions {
  // Huber loss on each corner's noise-normalised residual: beyond this radius it grows linearly.
  double huber_sigmas = 3.5;
  // A corner whose normalised residual radius exceeds this is reported as an outlier (for an
  // inlier, chi-square with 2 degrees of freedom: 1 in 3000 passes 4).
  double outlier_sigmas = 4;
  // A view whose normalised RMS exceeds this, or with more than 10% outlier corners, is flagged.
  double outlier_view_rms = 2;
  int max_iterations = 200;
  // Where the depth and projection uncertainties are evaluated; 0 = the median board distance.
  double working_distance_mm = 0;
  // One line per Ceres iteration and per stage, when set.
  std::function<void(const std::string&)> progress;
};

struct ViewResidual {
  std::string name;
  int corners = 0;
  double camera_rms_px = 0;  // per coordinate
  double projector_rms_px = 0;
  int outlier_corners = 0;
  bool outlier = false;
};

struct CornerResidual {
  int view = 0;                     // index into the views used
  int corner = 0;                   // index on the board
  Eigen::Vector2d camera_px{0, 0};  // observed minus predicted
  Eigen::Vector2d projector_px{0, 0};
  bool outlier = false;
};

struct CalibrationResult {
  RigModel rig;      // with its uncertainty
  RigModel initial;  // OpenCV's calibrateCamera per device, the extrinsics averaged over views
  double camera_sigma_px = 0;  // noise estimated from the residuals, per coordinate
  double projector_sigma_px = 0;
  std::vector<ViewResidual> views;
  std::vector<CornerResidual> corners;
  std::vector<std::string> skipped;   // views not used, with the reason
  std::vector<Pose> board_to_camera;  // per view used
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;  // of the last round, in its weights
  // 1-sigma radius over a grid of camera pixels (sample spacing `map_step` pixels, the first at
  // (0, 0)): the camera projection, the projector projection and the depth, all at the working
  // distance.
  int map_step = 0;
  Grid<float> camera_projection_px, projector_projection_px, depth_mm;
  // The full covariance of camera intrinsics (9), projector intrinsics (9), extrinsics
  // (axis-angle 3, translation 3), in that order.
  Eigen::Matrix<double, 24, 24> covariance = Eigen::Matrix<double, 24, 24>::Zero();
};

// At least this many board views with enough corners are needed.
inline constexpr int kMinimumViews = 6;
// A view is used when it has at least this many corners with a projector pixel: with fewer it
// says too little about its own pose to help.
inline constexpr int kMinimumCorners = 12;

// Which ninths of a `width` x `height` image (a 3 x 3 grid) no camera corner of `views` falls in:
// "no corners yet in the top left, bottom right", or "every ninth of the image has corners".
std::string uncoveredRegions(const std::vector<BoardObservation>& views, int width, int height);

// `projector_width` x `projector_height`: the projector's resolution (the pattern size). Throws
// gridscan::Error when fewer than kMinimumViews views are good, saying how many more are needed
// and which parts of the image no corner covers yet.
CalibrationResult calibrateRig(const std::vector<BoardObservation>& views, int camera_width,
                               int camera_height, int projector_width, int projector_height,
                               const CalibrationOptions& options = {});

}  // namespace gridscan::calib
