// Temporal unwrapping on one image row (internal to pipeline/decode): the wrapped phases of one
// projector axis to the absolute projector coordinate along it, in projector pixels. A pixel whose
// codes disagree gets NaN, so it is invalid rather than wrong.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "pipeline/decode/internal/simd.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::detail {

constexpr int kMaxFrequencies = 8;

// The heterodyne levels: level 0 holds the F periods (projector pixels), level l + 1 the beats of
// level l's neighbours, the top level one period covering the axis. A weight is 1/P^2 normalised
// per level, times P, since the coordinates it weighs count cycles of their own period.
// Tolerances are fractions of a cycle.
struct HeterodynePlan {
  std::array<std::array<float, kMaxFrequencies>, kMaxFrequencies> period{}, inverse_period{},
      weight{};
  std::array<float, kMaxFrequencies> tolerance{};  // per level
  // The top level's coordinate is wrapped into [low, low + P_top); this is low / P_top + 1/2.
  float top_shift = 0;
};

// Step i (i >= 1) joins period i to the modulus M, the product of the periods before it;
// inverse_modulus is M^-1 mod P_i.
struct NumberTheoreticPlan {
  std::array<float, kMaxFrequencies> period{}, inverse_period{}, weight{}, tolerance{}, modulus{},
      inverse_modulus{};
  float range = 0;       // product of all periods
  float wrap_above = 0;  // coordinates above this are below zero by one range
  float order_tolerance = 0;
};

#if !defined(GRIDSCAN_DECODE_PIXEL_PER_TARGET)  // see decode_kernel.cpp
#include "pipeline/decode/internal/unwrap_pixel.inc"
#endif

class TemporalUnwrap {
 public:
  // `max_period_residual`: each frequency's unwrapped coordinate must lie within this fraction of
  // its period of the combined one. `max_order_residual` (nt only): the pairwise differences of
  // the fringe positions must lie within this many projector pixels of an integer.
  TemporalUnwrap(const PatternSequence& sequence, PatternAxis axis, float max_period_residual,
                 float max_order_residual);
  // Heterodyne and number-theoretic: `phases` holds the axis' F wrapped-phase rows (in
  // [-pi, pi], the sequence's order); writes the coordinate to `coordinate`, NaN in the chunks
  // `live` marks dead (see simd.h; nullptr: none is).
  void unwrapRow(const float* const* phases, int width, const std::uint8_t* live,
                 float* coordinate) const;

  // Gray code: G + 1 Gray rows (the G bits, most significant first, then the complementary bit),
  // each thresholded against the background A; `code` is scratch (4 row buffers). Samples whose
  // distance to A is under half the modulation B, where the code must be clear (the Gray bits
  // mid-period, the complementary bit near period edges), make the pixel inconsistent.
  void unwrapGrayRow(const float* phase, const std::uint8_t* const* gray, const float* background,
                     const float* modulation, int width, std::vector<float>& code,
                     float* coordinate) const;
  void unwrapGrayRow(const float* phase, const std::uint16_t* const* gray, const float* background,
                     const float* modulation, int width, std::vector<float>& code,
                     float* coordinate) const;

  PatternCodec codec() const { return codec_; }
  const HeterodynePlan& heterodynePlan() const { return heterodyne_; }
  const NumberTheoreticPlan& numberTheoreticPlan() const { return number_theoretic_; }
  int frequencies() const { return int(periods_.size()); }
  const std::vector<float>& periods() const { return periods_; }
  int grayBits() const { return gray_bits_; }

 private:
  PatternCodec codec_;
  std::vector<float> periods_;
  float extent_;
  float max_period_residual_;
  float max_order_residual_;
  int gray_bits_ = 0;
  HeterodynePlan heterodyne_;
  NumberTheoreticPlan number_theoretic_;
};

}  // namespace gridscan::detail
