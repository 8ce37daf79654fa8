// The report's images, as 8-bit grayscale PNGs:
//   residuals: a row of cells per view (in the report's order), a cell per board corner, its
//     brightness the corner's larger noise-normalised residual radius (camera or projector),
//     0 at 0 and white at 4 sigma and beyond; black where the corner was not used.
//   uncertainty: the depth standard deviation over the image at the working distance, a pixel per
//     map sample enlarged 8 x, white at the map's maximum (the report gives its value).
#pragma once

#include <filesystem>

#include "calib/rig_calibration.h"

namespace gridscan::calib {

void writeResidualImage(const std::filesystem::path& path, const CalibrationResult& result,
                        int board_corners);
void writeUncertaintyImage(const std::filesystem::path& path, const CalibrationResult& result);

}  // namespace gridscan::calib
