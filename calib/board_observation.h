// What one board view contributes to a calibration: the corners found in its white frame, each
// with its camera pixel, its position on the board and its projector pixel from the decoded phase.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "calib/projector_corners.h"
#include "pipeline/core/grid.h"
#include "pipeline/decode/frame_set.h"
#include "pipeline/io/board_session_file.h"

namespace gridscan::calib {

struct BoardObservation {
  std::string name;
  bool found = false;   // the board was detected
  std::string problem;  // why not
  // The corners kept, index-aligned: their index on the board (row-major), board-frame point,
  // camera pixel and projector pixel.
  std::vector<int> corner;
  std::vector<Eigen::Vector3d> object;
  std::vector<Eigen::Vector2d> camera;
  std::vector<Eigen::Vector2d> projector;
  // One line per corner that was found but not kept: "corner 12 (row 1, column 4): why".
  std::vector<std::string> rejected;
};

// Detects the board in `white`, decodes `frames` (both fringe orientations) to absolute projector
// coordinates and fits each corner's projector pixel. Throws gridscan::Error naming `name` when
// the frames cannot be decoded at all (one orientation only, a white frame of another size).
BoardObservation observeBoard(const std::string& name, const FrameSet& frames,
                              const FrameImage& white, const BoardGeometry& board,
                              const ProjectorCornerOptions& options = {});

}  // namespace gridscan::calib
