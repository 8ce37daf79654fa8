#include "pipeline/decode/internal/phase_shift.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "pipeline/decode/internal/simd.h"

namespace gridscan::detail {
namespace {

// Samples to float, one frame row at a time, into a row buffer that stays in L1. Fed the 8-bit
// samples directly, GCC sizes the phase loop's vectors by them (64 pixels a vector on AVX-512, four
// registers per float value) and spills; over float rows it takes 16 pixels a vector.
template <typename T>
GRIDSCAN_DECODE_INLINE void convert(const T* __restrict samples, int width, float* __restrict out) {
  for (int u = 0; u < width; ++u) out[u] = float(samples[u]);
}

// The outputs are __restrict in the clone's own parameters: GCC drops it from an inlined
// function's.
template <int N>
GRIDSCAN_DECODE_INLINE void fused(const float* const* __restrict rows, int width,
                                  float* __restrict phase, float* __restrict background,
                                  float* __restrict modulation, float* __restrict peak) {
  for (int u = 0; u < width; ++u) {
    float s = 0, c = 0, sum = 0, top = peak[u];
    phaseSums<N>([&](int n) GRIDSCAN_DECODE_LAMBDA { return rows[n][u]; }, s, c, sum, top);
    peak[u] = top;
    finishPixel(s, c, sum, 1.0f / N, phase[u], background[u], modulation[u]);
  }
}

GRIDSCAN_DECODE_LOOP void fusedRow(int steps, const float* const* rows, int width,
                                   float* __restrict phase, float* __restrict background,
                                   float* __restrict modulation, float* __restrict peak) {
  withCount<3, kMaxFusedSteps>(steps, [&](auto n) GRIDSCAN_DECODE_LAMBDA {
    fused<n>(rows, width, phase, background, modulation, peak);
  });
}

// Longer sequences: one pass per step into S, C and the sum.
template <typename T>
GRIDSCAN_DECODE_INLINE void accumulate(const T* samples, int width, float sin_delta,
                                       float cos_delta, bool first, float* __restrict s,
                                       float* __restrict c, float* __restrict sum,
                                       float* __restrict peak) {
  const float keep = first ? 0.0f : 1.0f;
  for (int u = 0; u < width; ++u) {
    const float x = float(samples[u]);
    s[u] = keep * s[u] + x * sin_delta;
    c[u] = keep * c[u] + x * cos_delta;
    sum[u] = keep * sum[u] + x;
    peak[u] = peak[u] > x ? peak[u] : x;
  }
}

GRIDSCAN_DECODE_LOOP void accumulateRow(const std::uint8_t* samples, int width, float sin_delta,
                                        float cos_delta, bool first, float* s, float* c, float* sum,
                                        float* peak) {
  accumulate(samples, width, sin_delta, cos_delta, first, s, c, sum, peak);
}

GRIDSCAN_DECODE_LOOP void accumulateRow(const std::uint16_t* samples, int width, float sin_delta,
                                        float cos_delta, bool first, float* s, float* c, float* sum,
                                        float* peak) {
  accumulate(samples, width, sin_delta, cos_delta, first, s, c, sum, peak);
}

GRIDSCAN_DECODE_LOOP void finishRow(const float* __restrict s, const float* __restrict c,
                                    const float* __restrict sum, int width, float inv_n,
                                    float* __restrict phase, float* __restrict background,
                                    float* __restrict modulation) {
  for (int u = 0; u < width; ++u)
    finishPixel(s[u], c[u], sum[u], inv_n, phase[u], background[u], modulation[u]);
}

template <typename T>
GRIDSCAN_DECODE_INLINE void peakOnly(const T* samples, int width, float* __restrict peak) {
  for (int u = 0; u < width; ++u) {
    const float x = float(samples[u]);
    peak[u] = peak[u] > x ? peak[u] : x;
  }
}

}  // namespace

GRIDSCAN_DECODE_LOOP void convertRow(const std::uint8_t* samples, int width,
                                     float* __restrict out) {
  convert(samples, width, out);
}

GRIDSCAN_DECODE_LOOP void convertRow(const std::uint16_t* samples, int width,
                                     float* __restrict out) {
  convert(samples, width, out);
}

GRIDSCAN_DECODE_LOOP void liveChunks(const MaskThresholds& t, float scale,
                                     const float* background_sum, const float* modulation_sum,
                                     const float* peak, int width, std::uint8_t* __restrict live) {
  forLiveChunks(
      nullptr, width,
      [&](int u0, auto n) GRIDSCAN_DECODE_LAMBDA {
        std::int32_t count = 0;  // an integer sum vectorises, a bool reduction does not
        for (int u = u0; u < u0 + n; ++u)
          count += std::int32_t(unmaskedFlag(t, background_sum[u] * scale,
                                             std::sqrt(modulation_sum[u] * scale), peak[u]));
        live[u0 / kChunk] = count > 0;
      },
      [](int, int) {});
}

PhaseShiftRow::PhaseShiftRow(int steps, int width) : steps_(steps), width_(width) {
  if (steps <= kMaxFusedSteps) {
    buffer_.resize(std::size_t(std::max(steps, 3)) * std::size_t(width));
    return;
  }
  for (int n = 0; n < steps; ++n) {
    const double delta = 2 * std::numbers::pi * n / steps;
    sin_.push_back(float(std::sin(delta)));
    cos_.push_back(float(std::cos(delta)));
  }
  buffer_.resize(3 * std::size_t(width));
}

// For N up to 8 the N frame rows are converted to float in L1 row buffers and one pass makes the
// phase, so each frame is read from memory once; longer sequences accumulate S, C and the sum one
// step at a time.
template <typename T>
void PhaseShiftRow::runTyped(const T* const* rows, float* phase, float* background,
                             float* modulation, float* peak) {
  if (steps_ <= kMaxFusedSteps) {
    const float* converted[kMaxFusedSteps];
    for (int n = 0; n < steps_; ++n) {
      float* row = buffer_.data() + std::size_t(n) * std::size_t(width_);
      convertRow(rows[n], width_, row);
      converted[n] = row;
    }
    return fusedRow(steps_, converted, width_, phase, background, modulation, peak);
  }
  float *s = buffer_.data(), *c = s + width_, *sum = c + width_;
  for (int n = 0; n < steps_; ++n)
    accumulateRow(rows[n], width_, sin_[std::size_t(n)], cos_[std::size_t(n)], n == 0, s, c, sum,
                  peak);
  finishRow(s, c, sum, width_, 1.0f / float(steps_), phase, background, modulation);
}

void PhaseShiftRow::run(const std::uint8_t* const* rows, float* phase, float* background,
                        float* modulation, float* peak) {
  runTyped(rows, phase, background, modulation, peak);
}

void PhaseShiftRow::run(const std::uint16_t* const* rows, float* phase, float* background,
                        float* modulation, float* peak) {
  runTyped(rows, phase, background, modulation, peak);
}

GRIDSCAN_DECODE_LOOP void trackPeak(const std::uint8_t* samples, int width, float* peak) {
  peakOnly(samples, width, peak);
}

GRIDSCAN_DECODE_LOOP void trackPeak(const std::uint16_t* samples, int width, float* peak) {
  peakOnly(samples, width, peak);
}

}  // namespace gridscan::detail
