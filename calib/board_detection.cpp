#include "calib/board_detection.h"

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <variant>

namespace gridscan::calib {

BoardDetection detectBoard(const FrameImage& white, int bit_depth, const BoardGeometry& board) {
  cv::Mat gray;
  if (const auto* image = std::get_if<Image8>(&white)) {
    gray = cv::Mat(image->height(), image->width(), CV_8U, const_cast<std::uint8_t*>(image->data()))
               .clone();
  } else {
    const Image16& wide = std::get<Image16>(white);
    cv::Mat(wide.height(), wide.width(), CV_16U, const_cast<std::uint16_t*>(wide.data()))
        .convertTo(gray, CV_8U, 255.0 / double((1 << bit_depth) - 1));
  }
  BoardDetection out;
  std::vector<cv::Point2f> corners;
  // Accuracy: the corner's subpixel position from the whole saddle, not the fast first guess.
  const int flags = cv::CALIB_CB_ACCURACY | cv::CALIB_CB_NORMALIZE_IMAGE;
  out.found =
      cv::findChessboardCornersSB(gray, cv::Size(board.corners_x, board.corners_y), corners, flags);
  if (!out.found) {
    out.problem = "no " + std::to_string(board.corners_x) + "x" + std::to_string(board.corners_y) +
                  " checkerboard found in the white frame";
    return out;
  }
  // The saddle point refined by gradient orthogonality: the board's edges stay straight lines
  // through the corner under any perspective, so this is unbiased on a tilted board, where the
  // detector's own estimate drifts by up to a tenth of a pixel. The window is a quarter of the
  // smallest corner spacing, so it never reaches the next corner.
  double spacing = 1e9;
  for (int j = 0; j < board.corners_y; ++j)
    for (int i = 0; i + 1 < board.corners_x; ++i) {
      const std::size_t a = std::size_t(j * board.corners_x + i);
      spacing = std::min(spacing, double(cv::norm(corners[a] - corners[a + 1])));
    }
  const int half = std::clamp(int(spacing / 4), 2, 20);
  cv::cornerSubPix(gray, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-4));
  for (const cv::Point2f& c : corners) out.corners.emplace_back(c.x, c.y);
  return out;
}

std::vector<Eigen::Vector3d> boardObjectPoints(const BoardGeometry& board) {
  std::vector<Eigen::Vector3d> points;
  for (int j = 0; j < board.corners_y; ++j)
    for (int i = 0; i < board.corners_x; ++i)
      points.emplace_back(i * board.square_mm, j * board.square_mm, 0);
  return points;
}

}  // namespace gridscan::calib
