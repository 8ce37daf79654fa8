// The text report of a calibration: the solution with its standard deviations, the noise, the
// residuals per view (outlier views flagged by name) and the corners that were rejected or are
// outliers, and the uncertainty of projection and depth at the working distance.
#pragma once

#include <string>
#include <vector>

#include "calib/board_observation.h"
#include "calib/rig_calibration.h"

namespace gridscan::calib {

std::string calibrationReport(const CalibrationResult& result,
                              const std::vector<BoardObservation>& views);

}  // namespace gridscan::calib
