// Projector pixels of the board's corners from the decoded absolute phase: around each camera
// corner, a plane (u_p, v_p) = a + B (u - u_c, v - v_c) fitted by least squares to the decoded
// projector coordinates of the neighbourhood, and read at the corner. Each corner gets its own
// fit, so lens distortion and perspective are followed across the board (one homography per board
// would not). A corner whose neighbourhood decoded too little, or whose coordinates do not lie on
// a plane (an occlusion or projector edge, a decoding error), is rejected with the reason.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipeline/core/grid.h"

namespace gridscan::calib {

struct ProjectorCornerOptions {
  // Half the side of the square neighbourhood, camera pixels. Over 13 x 13 pixels the mapping's
  // curvature moves the plane's centre by far less than the decoding noise averages out.
  int radius = 6;
  // Fraction of the neighbourhood's pixels that must have decoded.
  double min_valid_fraction = 0.7;
  // RMS of the fit's residuals above this (projector pixels): not a plane.
  double max_fit_rms = 0.5;
};

struct ProjectorCorner {
  bool valid = false;
  Eigen::Vector2d projector{0, 0};
  double fit_rms = 0;    // projector pixels
  int pixels = 0;        // decoded pixels of the neighbourhood used
  std::string rejected;  // why, when not valid
};

// One per camera corner. `projector_u`, `projector_v`: DecodeMaps' absolute coordinates, NaN where
// not decoded.
std::vector<ProjectorCorner> projectorCorners(const Grid<float>& projector_u,
                                              const Grid<float>& projector_v,
                                              const std::vector<Eigen::Vector2d>& camera_corners,
                                              const ProjectorCornerOptions& options = {});

}  // namespace gridscan::calib
