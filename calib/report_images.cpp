#include "calib/report_images.h"

#include <algorithm>
#include <cmath>

#include "pipeline/io/png_image.h"

namespace gridscan::calib {
namespace {

constexpr int kCell = 8;
constexpr double kProjectionUnitPx = 1e-3;

}  // namespace

void writeResidualImage(const std::filesystem::path& path, const CalibrationResult& result,
                        int board_corners) {
  Image8 image(std::max(1, board_corners) * kCell,
               std::max<int>(1, int(result.views.size())) * kCell, 0);
  for (const CornerResidual& c : result.corners) {
    const double radius = std::max(c.camera_px.norm() / result.camera_sigma_px,
                                   c.projector_px.norm() / result.projector_sigma_px);
    const auto level = std::uint8_t(std::lround(255 * std::min(1.0, radius / 4)));
    for (int y = 0; y < kCell; ++y)
      for (int x = 0; x < kCell; ++x)
        if (c.corner < board_corners) image(c.corner * kCell + x, c.view * kCell + y) = level;
  }
  writePng(path, image);
}

void writeUncertaintyImage(const std::filesystem::path& path, const CalibrationResult& result) {
  const Grid<float>& map = result.depth_mm;
  float top = 0;
  for (std::size_t i = 0; i < map.size(); ++i) top = std::max(top, map[i]);
  Image8 image(map.width() * kCell, map.height() * kCell, 0);
  for (int v = 0; v < image.height(); ++v)
    for (int u = 0; u < image.width(); ++u)
      image(u, v) = top > 0 ? std::uint8_t(std::lround(255 * map(u / kCell, v / kCell) / top)) : 0;
  writePng(path, image);
}

void writeProjectionImage(const std::filesystem::path& path, const CalibrationResult& result,
                          ProjectionDevice device) {
  const Grid<float>& map = device == ProjectionDevice::kCamera ? result.camera_projection_px
                                                               : result.projector_projection_px;
  Image16 image(map.width() * kCell, map.height() * kCell, 0);
  for (int v = 0; v < image.height(); ++v)
    for (int u = 0; u < image.width(); ++u)
      image(u, v) = std::uint16_t(
          std::min(65535.0, std::round(double(map(u / kCell, v / kCell)) / kProjectionUnitPx)));
  writePng(path, image);
}

}  // namespace gridscan::calib
