// Straight-line helpers for the decoder's row loops (internal to pipeline/decode).
//
// The decode sources are compiled with -fno-trapping-math -fno-math-errno
// (pipeline/CMakeLists.txt), so GCC turns the conditionals of these loops into blends and
// vectorises them. GRIDSCAN_DECODE_LOOP compiles a row function for the x86-64 baseline, x86-64-v3
// (AVX2 + FMA) and x86-64-v4 (AVX-512), and the loader picks what the CPU runs. Unlike the grid
// algorithms' clones these may contract to FMA: a decoded depth is a measurement with noise far
// above the last bit, not a topology that must be the same on every machine.
#pragma once

#include <cmath>
#include <numbers>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GRIDSCAN_DECODE_LOOP \
  __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define GRIDSCAN_DECODE_LOOP
#endif

// For the templates a GRIDSCAN_DECODE_LOOP function dispatches to: inlined, they are compiled for
// each clone's target; left out of line they would run as baseline code.
#define GRIDSCAN_DECODE_INLINE inline __attribute__((always_inline))

namespace gridscan::detail {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kTwoPi = 2 * std::numbers::pi_v<float>;

// x rounded to the nearest integer (ties to even), as a float, for |x| < 2^22: adding and
// subtracting 1.5 * 2^23 leaves no fraction bits. Plain arithmetic, so it vectorises on SSE2 too
// (std::nearbyint needs SSE4.1), and NaN stays NaN instead of becoming an undefined integer.
inline float roundNearest(float x) {
  constexpr float kMagic = 12582912.0f;
  return (x + kMagic) - kMagic;
}

// atan2(y, x) in [-pi, pi] to within 2e-6 rad: a degree-11 odd minimax polynomial for atan on
// [0, 1] and the octant folded back by blends. atan2(0, 0) is NaN (the pixel has no modulation and
// is masked anyway).
inline float atan2Approx(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  const float big = ax > ay ? ax : ay, small = ax > ay ? ay : ax;
  const float t = small / big, s = t * t;
  float r =
      t * (0.99997726f +
           s * (-0.33262347f +
                s * (0.19354346f + s * (-0.11643287f + s * (0.05265332f + s * -0.01172120f)))));
  r = ay > ax ? kPi / 2 - r : r;
  r = x < 0 ? kPi - r : r;
  return y < 0 ? -r : r;
}

}  // namespace gridscan::detail
