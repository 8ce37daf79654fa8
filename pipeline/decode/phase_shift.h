// N-step phase shifting on one image row (internal to pipeline/decode).
//
// With I_n the sample of step n and delta_n = 2 pi n / N, least squares gives
//   S = sum I_n sin delta_n,  C = sum I_n cos delta_n,
//   phase = atan2(S, C),  A = sum I_n / N,  B = 2 / N * sqrt(S^2 + C^2)
// for I_n = A + B cos(phase - delta_n). For N up to 8 the N frame rows are converted to float in
// L1 row buffers and one pass makes the phase, so each frame is read from memory once; longer
// sequences accumulate S, C and the sum one step at a time in row buffers.
#pragma once

#include <cstdint>
#include <vector>

namespace gridscan::detail {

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
  std::vector<float> sin_, cos_;  // N > 8 only: the fused kernels have them as constants
  // N <= 8: the N rows as float; longer sequences: S, C and the sum.
  std::vector<float> buffer_;
};

// Takes a frame row that only counts for saturation (Gray code frames) into `peak`.
void trackPeak(const std::uint8_t* samples, int width, float* peak);
void trackPeak(const std::uint16_t* samples, int width, float* peak);

// The masks the phase sums decide, per chunk of kChunk pixels (simd.h): live[c] = 1 when chunk c
// has a pixel that is neither saturated (peak >= saturation) nor dark (mean A < dark) nor without
// modulation (RMS B < modulation). `scale` turns the sums over frequencies and axes into means.
// The decoder's final masks are the same tests, so a dead chunk holds no valid pixel.
struct MaskThresholds {
  float saturation, dark, modulation;
};
void liveChunks(const MaskThresholds& t, float scale, const float* background_sum,
                const float* modulation_sum, const float* peak, int width, std::uint8_t* live);

}  // namespace gridscan::detail
