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
#include <cstdint>
#include <numbers>
#include <type_traits>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GRIDSCAN_DECODE_LOOP \
  __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define GRIDSCAN_DECODE_LOOP
#endif

// For the templates a GRIDSCAN_DECODE_LOOP function dispatches to: inlined, they are compiled for
// each clone's target; left out of line they would run as baseline code.
#define GRIDSCAN_DECODE_INLINE inline __attribute__((always_inline))
// The same for a lambda called from such a function.
#define GRIDSCAN_DECODE_LAMBDA __attribute__((always_inline))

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

// Unwrapping and triangulation run over a row in chunks of kChunk pixels and skip a chunk in which
// no pixel can be valid (every one dark, saturated or without modulation: background and shadow,
// about half of a typical view). `live` holds a flag per chunk; nullptr means every chunk is live.
constexpr int kChunk = 16;

// Calls body(u0, n) for each live chunk and skip(u0, n) for the others. For a full chunk n is a
// std::integral_constant, so the body's loop over it has a constant count and vectorises without
// a remainder.
template <typename Body, typename Skip>
GRIDSCAN_DECODE_INLINE void forLiveChunks(const std::uint8_t* live, int width, Body&& body,
                                          Skip&& skip) {
  int u0 = 0;
  for (; u0 + kChunk <= width; u0 += kChunk) {
    if (!live || live[u0 / kChunk])
      body(u0, std::integral_constant<int, kChunk>{});
    else
      skip(u0, kChunk);
  }
  if (u0 == width) return;
  if (!live || live[u0 / kChunk])
    body(u0, width - u0);
  else
    skip(u0, width - u0);
}

}  // namespace gridscan::detail
