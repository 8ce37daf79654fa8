// Measuring the projector's gamma (light L0 + C d^gamma for a drive value d) from camera frames of
// flat drive levels, so that PatternSpec::gamma can pre-compensate it (docs/decoding.md).
#pragma once

#include <span>
#include <vector>

#include "pipeline/decode/frame_set.h"

namespace gridscan {

struct ProjectorResponse {
  double gamma = 1;           // the fit of r(d) = d^gamma
  std::vector<double> drive;  // the levels measured, ascending
  // r(d) = (I(d) - I(0)) / (I(1) - I(0)), the normalised response averaged over the pixels used
  std::vector<double> response;
  double rms_residual = 0;  // of r(d) against d^gamma over the levels
  std::size_t pixels = 0;   // pixels used
};

// `drives` (each in [0, 1], 0 and 1 among them, at least one strictly between) and one frame per
// drive, all of one size and `bit_depth`. Pixels are used where I(1) - I(0) is at least 10% of full
// scale and I(1) is below saturation. Throws gridscan::Error naming what is wrong: mismatched
// counts or sizes, drives out of range or missing 0 or 1, or too few usable pixels (under 1000).
ProjectorResponse measureProjectorResponse(std::span<const double> drives,
                                           std::span<const FrameImage> frames, int bit_depth);

}  // namespace gridscan
