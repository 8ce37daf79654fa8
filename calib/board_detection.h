// Finding the checkerboard's inner corners in the white frame of a board view.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pipeline/core/grid.h"
#include "pipeline/io/board_session_file.h"

namespace gridscan::calib {

struct BoardDetection {
  bool found = false;
  // corners_x * corners_y camera pixels (pixel centres at integers), row by row in OpenCV's
  // order, when found.
  std::vector<Eigen::Vector2d> corners;
  std::string problem;  // why not, when not found
};

// cv::findChessboardCornersSB on the frame (a 16-bit frame is scaled to 8 bits by its bit depth).
BoardDetection detectBoard(const FrameImage& white, int bit_depth, const BoardGeometry& board);

// The inner corners in the board frame (z = 0), in detectBoard's order: (i, j) * square.
std::vector<Eigen::Vector3d> boardObjectPoints(const BoardGeometry& board);

}  // namespace gridscan::calib
