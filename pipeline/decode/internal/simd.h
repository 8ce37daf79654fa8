// Straight-line per-pixel helpers for the decoder's row loops and its kernel (internal to
// pipeline/decode), and the row loops' SIMD clones. docs/decoding.md says how they vectorise.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <type_traits>

#include "pipeline/internal/branchless.h"

// A row function compiled for the x86-64 baseline, x86-64-v3 (AVX2 + FMA) and x86-64-v4 (AVX-512),
// the loader picking what the CPU runs. These clones may contract to FMA, so a decode may differ in
// its last bits from one CPU to another.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GRIDSCAN_DECODE_LOOP \
  __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define GRIDSCAN_DECODE_LOOP
#endif

// For what a GRIDSCAN_DECODE_LOOP function calls: inlined, it is compiled for each clone's target;
// left out of line it would run as baseline code.
#define GRIDSCAN_DECODE_INLINE inline __attribute__((always_inline))
// The same for a lambda called from such a function.
#define GRIDSCAN_DECODE_LAMBDA __attribute__((always_inline))

namespace gridscan::detail {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kTwoPi = 2 * std::numbers::pi_v<float>;

// The per-pixel expressions here and in the *.inc files take V = float (the row loops) or, in
// decode_kernel.cpp, V = HwyFloats (hwy_floats-inl.h), which brings its own overloads of these.
GRIDSCAN_DECODE_INLINE float absValue(float x) {
  return std::fabs(x);
}
template <typename V>
using MaskOf = decltype(V{} < V{});  // bool, or a vector mask

// b where a < b, else a (larger); a where a < b, else b (smaller). NaN handling as written.
template <typename V>
GRIDSCAN_DECODE_INLINE V larger(V a, V b) {
  return a < b ? b : a;
}
template <typename V>
GRIDSCAN_DECODE_INLINE V smaller(V a, V b) {
  return a < b ? a : b;
}

// r (>= 0) with the sign bit of y: -r where y < 0 or y is -0.
GRIDSCAN_DECODE_INLINE float withSignOf(float r, float y) {
  return std::copysign(r, y);
}

// x where a < b (a <= b), else y.
template <typename V>
GRIDSCAN_DECODE_INLINE V ifLess(V a, V b, V x, V y) {
  return a < b ? x : y;
}
template <typename V>
GRIDSCAN_DECODE_INLINE V ifLessEqual(V a, V b, V x, V y) {
  return a <= b ? x : y;
}

// x rounded to the nearest integer (ties to even), as a float, for |x| < 2^22; NaN stays NaN.
template <typename V>
GRIDSCAN_DECODE_INLINE V roundNearest(V x) {
  // 1.5 * 2^23: the sum keeps no fraction bits. Plain arithmetic vectorises on SSE2 too, where
  // std::nearbyint needs SSE4.1, and keeps NaN where a conversion to integer would not.
  constexpr float kMagic = 12582912.0f;
  return (x + kMagic) - kMagic;
}

// x minus its nearest integer, in [-0.5, 0.5], for |x| < 2^22.
template <typename V>
GRIDSCAN_DECODE_INLINE V minusNearest(V x) {
  return x - roundNearest(x);
}

#if !defined(GRIDSCAN_DECODE_PIXEL_PER_TARGET)  // see decode_kernel.cpp
#include "pipeline/decode/internal/simd_pixel.inc"
#endif

// Calls f(std::integral_constant<int, K>{}) with K = n clamped to [Lo, Hi], so that f's loops over
// K unroll and only its loop over pixels is left to vectorise; f is compiled in the caller's clone.
template <int Lo, int Hi, typename F>
GRIDSCAN_DECODE_INLINE void withCount(int n, F&& f) {
  if constexpr (Lo == Hi)
    f(std::integral_constant<int, Lo>{});
  else if (n <= Lo)
    f(std::integral_constant<int, Lo>{});
  else
    withCount<Lo + 1, Hi>(n, f);
}

// Unwrapping and triangulation run over a row in chunks of kChunk pixels and skip the chunks in
// which no pixel can be valid (every one dark, saturated or without modulation). A `live` row
// holds a flag per chunk, 1 for live; nullptr means every chunk is live.
constexpr int kChunk = 16;

// Calls body(u0, n) for each live chunk [u0, u0 + n) of the row and skip(u0, n) for the others. For
// a full chunk n is a std::integral_constant, so the body's loop over it vectorises without a
// remainder.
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

// forLiveChunks with the dead chunks' pixels of `out` set to NaN: no point.
template <typename Body>
GRIDSCAN_DECODE_INLINE void forLiveChunksOrNaN(const std::uint8_t* live, int width, float* out,
                                               Body&& body) {
  forLiveChunks(live, width, body, [&](int u0, int n) {
    std::fill_n(out + u0, n, std::numeric_limits<float>::quiet_NaN());
  });
}

}  // namespace gridscan::detail
