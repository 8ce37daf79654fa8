// What the decoder accepts as a measurement, and why it rejects a pixel.
#pragma once

#include <cstdint>

namespace gridscan {

struct DecodeOptions {
  // Thresholds are fractions of the camera's full scale (2^bit_depth - 1), so one set suits 8- and
  // 12-bit cameras.
  // Fringe modulation B (half the peak-to-peak amplitude of the sinusoid) below this: too little
  // signal for a phase. At B = 0.04 full scale (10 DN on an 8-bit camera) and 0.7 DN of noise a
  // 4-step phase has sigma 0.05 rad, which the heterodyne 20, 22, 24 px unwraps safely; below it
  // the coarse beat's order fails often enough for consistent-looking errors to get through.
  float min_modulation = 0.04f;
  // Mean intensity A below this: too dark (projector shadow, black surface).
  float min_background = 0.02f;
  // A sample at or above this is saturated, and its pixel is rejected: its phase would be biased.
  float saturation = 1.0f;
  // Temporal unwrapping: each frequency's unwrapped projector coordinate must agree with the
  // combined one to within this fraction of its own period, else the pixel is inconsistent
  // (invalid, never a wrong depth). Heterodyne beat levels use half of it; number-theoretic
  // periods at most 0.3 projector pixels (a wrong integer order there is 1 px off).
  float max_period_residual = 0.1f;
  // Threads that decode rows, taking a few at a time as they finish (0 = one per hardware thread).
  int threads = 1;
};

// Why a pixel has no depth (kValid when it has one).
enum class DecodeStatus : std::uint8_t {
  kValid = 0,
  kSaturated = 1,      // a sample at or above DecodeOptions::saturation
  kDark = 2,           // mean intensity below min_background
  kLowModulation = 3,  // modulation below min_modulation
  kInconsistent = 4,   // the frequencies (or Gray code and phase) disagree
  kOutOfRange = 5,     // the projector coordinate is outside the projector, or the depth is not
                       // in front of both camera and projector
};

}  // namespace gridscan
