// What the decoder accepts as a measurement, and why it rejects a pixel.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace gridscan {

// FringeDecoder's constructor throws gridscan::Error when a value is outside its range.
struct DecodeOptions {
  // The three thresholds are fractions of the camera's full scale (2^bit_depth - 1), in [0, 1], so
  // one set suits 8- and 12-bit cameras.
  // Fringe modulation B (half the peak-to-peak amplitude of the sinusoid) below this: too little
  // signal for a phase, kLowModulation (docs/decoding.md says why 0.04).
  float min_modulation = 0.04f;
  // Mean intensity A below this: too dark (projector shadow, black surface), kDark.
  float min_background = 0.02f;
  // A sample at or above this is saturated (its phase would be biased), kSaturated; above 0.
  float saturation = 1.0f;
  // Temporal unwrapping, in (0, 0.5): each frequency's unwrapped projector coordinate must agree
  // with the combined one to within this fraction of its own period, else the pixel is
  // kInconsistent (invalid, never a wrong depth). Heterodyne beat levels use half of it;
  // number-theoretic periods at most 0.3 projector pixels.
  float max_period_residual = 0.1f;
  // False: a pixel whose projector coordinates decode inside the projector is kValid whatever
  // depth the rig gives it (NaN, or behind camera or projector), and only DecodeMaps' coordinates
  // mean anything. For calibration, where the rig is what is being measured.
  bool require_depth = true;
  // Threads that decode rows, taking a few at a time as they finish (0 = one per hardware thread).
  int threads = 1;
  // The SIMD target of the decoding kernel (Highway): "" for the environment variable
  // GRIDSCAN_DECODE_TARGET, or when that is unset the best this CPU runs; else one of
  // decodeTargets() (fringe_decoder.h), so that one machine can test and time each.
  std::string target{};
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

// Pixels per DecodeStatus, which every decode can give (FringeDecoder::decode), fast or with maps.
struct DecodeCounts {
  std::array<std::size_t, 6> pixels{};  // indexed by the status' value
  std::size_t operator[](DecodeStatus s) const { return pixels[std::size_t(s)]; }
};

}  // namespace gridscan
