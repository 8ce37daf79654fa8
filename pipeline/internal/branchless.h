// Straight-line helpers for the row loops of the grid algorithms and the decoder (internal to
// pipeline/): a select and an inverse square root in which every operation runs unconditionally, so
// that GCC vectorises the loops around them also under its default -ftrapping-math and
// -fmath-errno (docs/grid-algorithms.md).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

// A hot row function of the grid algorithms, compiled for the x86-64 baseline (SSE2) and for AVX2
// without FMA, the loader picking what the CPU runs: both clones round every operation alike and
// give the same bits, so a mesh or a match does not depend on the machine.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GRIDSCAN_ROW_LOOP __attribute__((target_clones("default", "avx2")))
#else
#define GRIDSCAN_ROW_LOOP
#endif

namespace gridscan::detail {

// c ? a : b, branch-free. Always inlined: the decoder's AVX-512 kernel file uses it too, and an
// out-of-line copy built there could be linked in place of the baseline one.
inline __attribute__((always_inline)) float select(bool c, float a, float b) {
  const std::uint32_t mask = 0u - std::uint32_t(c);
  return std::bit_cast<float>((std::bit_cast<std::uint32_t>(a) & mask) |
                              (std::bit_cast<std::uint32_t>(b) & ~mask));
}
inline std::int32_t select(bool c, std::int32_t a, std::int32_t b) {
  const std::int32_t mask = -std::int32_t(c);
  return (a & mask) | (b & ~mask);
}
// The scalar reference paths (double) need no vectorising.
inline double select(bool c, double a, double b) {
  return c ? a : b;
}

// 1 / sqrt(x) for finite x > 0, to within 2 float ulps. NaN stays NaN.
inline float inverseSqrt(float x) {
  // The classic bit-level first guess, 3.4% off at worst; each Newton step squares the error.
  float y = std::bit_cast<float>(0x5f375a86u - (std::bit_cast<std::uint32_t>(x) >> 1));
  for (int i = 0; i < 3; ++i) y *= 1.5f - 0.5f * x * y * y;
  return y;
}
inline double inverseSqrt(double x) {
  return 1 / std::sqrt(x);
}

}  // namespace gridscan::detail
