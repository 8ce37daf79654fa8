// The report's images, as 8-bit grayscale PNGs:
//   residuals: a row of cells per view (in the report's order), a cell per board corner, its
//     brightness the corner's larger noise-normalised residual radius (camera or projector),
//     0 at 0 and white at 4 sigma and beyond; black where the corner was not used.
//   uncertainty: the depth standard deviation over the image at the working distance, a pixel per
//     map sample enlarged 8 x, white at the map's maximum (the report gives its value).
//   projection: the 1-sigma radius of a point's projection into the camera or the projector over
//     the camera image at the working distance, a pixel per map sample enlarged 8 x, as 16-bit
//     samples in thousandths of a pixel (65535 and beyond: 65.535 px or more), so that the image
//     holds the values and not only their shape; its maximum is the report's.
#pragma once

#include <filesystem>

#include "calib/rig_calibration.h"

namespace gridscan::calib {

void writeResidualImage(const std::filesystem::path& path, const CalibrationResult& result,
                        int board_corners);
void writeUncertaintyImage(const std::filesystem::path& path, const CalibrationResult& result);

enum class ProjectionDevice { kCamera, kProjector };
void writeProjectionImage(const std::filesystem::path& path, const CalibrationResult& result,
                          ProjectionDevice device);

}  // namespace gridscan::calib
