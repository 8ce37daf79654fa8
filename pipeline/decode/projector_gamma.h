// Measuring the projector's response so the patterns can pre-compensate it.
//
// A projector's light is not linear in its drive value: L(d) = L0 + C d^gamma, with gamma about 2.2
// for most. A sinusoid driven straight through it arrives distorted, and the N-step phase then has
// a ripple of N-1 and N+1 cycles per fringe period. The procedure: project flat images at a few
// drive levels (0 and 1 included), take one camera frame of each, and fit gamma to the normalised
// response r(d) = (I(d) - I(0)) / (I(1) - I(0)) = d^gamma, averaged over the pixels that are lit,
// unsaturated and well exposed. Compensation then is PatternSpec::gamma = the fitted value: the
// pattern generator drives d^(1/gamma), and the light becomes the intended sinusoid.
#pragma once

#include <span>
#include <vector>

#include "pipeline/decode/frame_set.h"

namespace gridscan {

struct ProjectorResponse {
  double gamma = 1;
  std::vector<double> drive;     // the levels measured, ascending
  std::vector<double> response;  // r(d), the mean normalised response at each level
  double rms_residual = 0;       // of r(d) against d^gamma over the levels
  std::size_t pixels = 0;        // pixels used
};

// `drives` (each in [0, 1], 0 and 1 among them, at least one strictly between) and one frame per
// drive, all of one size and `bit_depth`. Pixels are used where I(1) - I(0) is at least 10% of full
// scale and I(1) is below saturation. Throws gridscan::Error naming what is wrong: mismatched
// counts or sizes, drives out of range or missing 0 or 1, or too few usable pixels (under 1000).
ProjectorResponse measureProjectorResponse(std::span<const double> drives,
                                           std::span<const FrameImage> frames, int bit_depth);

}  // namespace gridscan
