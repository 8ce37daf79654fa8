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

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // see simd.h

// acc += x * w for a constant w, as an add, a subtraction or nothing where w is 1, -1 or 0.
template <float W, typename V>
GRIDSCAN_DECODE_INLINE void addScaled(V& acc, V x) {
  if constexpr (W == 1.0f)
    acc += x;
  else if constexpr (W == -1.0f)
    acc -= x;
  else if constexpr (W != 0.0f)
    acc += x * W;
}

// One frequency's N samples of a pixel, or of 16 (V = Floats, simd.h), `sample(n)`, added to S, C
// and the sum (which start at zero), and the largest raised into `peak`.
template <int N, typename V, typename Sample>
GRIDSCAN_DECODE_INLINE void phaseSums(Sample&& sample, V& s, V& c, V& sum, V& peak) {
  [&]<int... n>(std::integer_sequence<int, n...>) GRIDSCAN_DECODE_LAMBDA {
    ((addScaled<kPhaseSin[N - 3][n]>(s, sample(n)), addScaled<kPhaseCos[N - 3][n]>(c, sample(n)),
      sum += sample(n), peak = ifLess(sample(n), peak, peak, sample(n))),
     ...);
  }
  (std::make_integer_sequence<int, N>{});
}

// A and B^2 of one frequency added to the pixel's sums (B^2: one square root at the end, over the
// frequencies, instead of one per frequency).
template <typename V>
GRIDSCAN_DECODE_INLINE void addModulation(V s, V c, V sum, float inv_n, V& background,
                                          V& modulation) {
  background += sum * inv_n;
  modulation += (4 * inv_n * inv_n) * (s * s + c * c);
}

// The phase from S and C, with A and B^2 added.
template <typename V>
GRIDSCAN_DECODE_INLINE void finishPixel(V s, V c, V sum, float inv_n, V& phase, V& background,
                                        V& modulation) {
  phase = atan2Approx(s, c);
  addModulation(s, c, sum, inv_n, background, modulation);
}

// The masks' thresholds in DN: saturated at or above `saturation`, dark below `dark` (mean A),
// without modulation below `modulation` (RMS B).
struct MaskThresholds {
  float saturation, dark, modulation;
};

// 1 where a pixel (or each of 16, V = Floats) with mean A `texture`, RMS B `confidence` and largest
// sample `peak` passes all three masks, else 0: the tests of FringeDecoder's last pass
// (fringe_decoder.cpp), which must stay the same. The values are finite (sums of samples), so a >=
// here is that pass's !(<).
template <typename V>
GRIDSCAN_DECODE_INLINE V unmaskedFlag(const MaskThresholds& t, V texture, V confidence, V peak) {
  const V zero{};
  return ifLessEqual(splat<V>(t.modulation), confidence,
                     ifLessEqual(splat<V>(t.dark), texture,
                                 ifLess(peak, splat<V>(t.saturation), splat<V>(1), zero), zero),
                     zero);
}

#pragma GCC diagnostic pop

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
