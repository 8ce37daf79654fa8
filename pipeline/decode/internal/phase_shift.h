// N-step phase shifting on one image row (internal to pipeline/decode): with I_n the sample of step
// n and delta_n = 2 pi n / N, S = sum I_n sin delta_n and C = sum I_n cos delta_n give the wrapped
// phase atan2(S, C), the mean A = sum I_n / N and the modulation B = 2 / N * sqrt(S^2 + C^2)
// (docs/decoding.md). Samples and A, B are in DN; phases in radians.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "pipeline/decode/internal/simd.h"

namespace gridscan::detail {

constexpr int kMaxFusedSteps = 8;

// sin and cos of 2 pi n / N for N = 3..8, row N - 3, with exact zeros and ones where they are:
// addScaled skips and adds those, which IEEE rules do not let the compiler fold itself (x * 0).
constexpr float kPhaseSin[6][kMaxFusedSteps] = {
    {0.0f, 0.866025404f, -0.866025404f},
    {0.0f, 1.0f, 0.0f, -1.0f},
    {0.0f, 0.951056516f, 0.587785252f, -0.587785252f, -0.951056516f},
    {0.0f, 0.866025404f, 0.866025404f, 0.0f, -0.866025404f, -0.866025404f},
    {0.0f, 0.781831482f, 0.974927912f, 0.433883739f, -0.433883739f, -0.974927912f, -0.781831482f},
    {0.0f, 0.707106781f, 1.0f, 0.707106781f, 0.0f, -0.707106781f, -1.0f, -0.707106781f},
};
constexpr float kPhaseCos[6][kMaxFusedSteps] = {
    {1.0f, -0.5f, -0.5f},
    {1.0f, 0.0f, -1.0f, 0.0f},
    {1.0f, 0.309016994f, -0.809016994f, -0.809016994f, 0.309016994f},
    {1.0f, 0.5f, -0.5f, -1.0f, -0.5f, 0.5f},
    {1.0f, 0.623489802f, -0.222520934f, -0.900968868f, -0.900968868f, -0.222520934f, 0.623489802f},
    {1.0f, 0.707106781f, 0.0f, -0.707106781f, -1.0f, -0.707106781f, 0.0f, 0.707106781f},
};

// The masks' thresholds in DN: saturated at or above `saturation`, dark below `dark` (mean A),
// without modulation below `modulation` (RMS B).
struct MaskThresholds {
  float saturation, dark, modulation;
};

#if !defined(GRIDSCAN_DECODE_PIXEL_PER_TARGET)  // see decode_kernel.cpp
#include "pipeline/decode/internal/phase_pixel.inc"
#endif

class PhaseShiftRow {
 public:
  PhaseShiftRow(int steps, int width);

  // One frequency: `rows` holds its N frame rows in step order. Writes the wrapped phase in
  // [-pi, pi], adds A and B^2 to `background` and `modulation` and raises `peak` to the largest
  // sample (the caller zeroes the three at the start of a row).
  void run(const std::uint8_t* const* rows, float* phase, float* background, float* modulation,
           float* peak);
  void run(const std::uint16_t* const* rows, float* phase, float* background, float* modulation,
           float* peak);

 private:
  template <typename T>
  void runTyped(const T* const* rows, float* phase, float* background, float* modulation,
                float* peak);

  int steps_;
  int width_;
  std::vector<float> sin_, cos_;  // N > 8 only (N <= 8 takes kPhaseSin and kPhaseCos)
  // N <= 8: the N rows as float; longer sequences: S, C and the sum.
  std::vector<float> buffer_;
};

// A frame row's samples as float.
void convertRow(const std::uint8_t* samples, int width, float* out);
void convertRow(const std::uint16_t* samples, int width, float* out);

// Takes a frame row that only counts for saturation (Gray code frames) into `peak`.
void trackPeak(const std::uint8_t* samples, int width, float* peak);
void trackPeak(const std::uint16_t* samples, int width, float* peak);

// The masks the phase sums decide, per chunk of kChunk pixels (simd.h): live[c] = 1 when chunk c
// has a pixel that is neither saturated (peak >= saturation) nor dark (mean A < dark) nor without
// modulation (RMS B < modulation). `scale` turns the sums over frequencies and axes into means.
// The decoder's final masks are the same tests, so a dead chunk holds no valid pixel.
void liveChunks(const MaskThresholds& t, float scale, const float* background_sum,
                const float* modulation_sum, const float* peak, int width, std::uint8_t* live);

}  // namespace gridscan::detail
