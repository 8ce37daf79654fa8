// Straight-line helpers for the grid row loops (internal to pipeline/).
//
// GCC vectorises a loop with a condition in it only if it can compute both arms unconditionally.
// Under the default -ftrapping-math and -fmath-errno it will not when an arm holds float
// arithmetic or a conversion (which may trap) or std::sqrt (which may set errno): `c ? x * y : z`
// then stays a branch and the whole loop stays scalar. These helpers select through the bits and
// take inverse square roots by Newton steps, so every operation runs unconditionally.
//
// GRIDSCAN_ROW_LOOP marks a hot row function for GCC's function multi-versioning: it is compiled
// for the x86-64 baseline (SSE2, 4 floats a register) and for AVX2 (8 floats), and the loader picks
// what the CPU runs. The clone is AVX2 without FMA on purpose: GCC contracts a * b + c into an FMA
// whenever the target has one, which rounds differently, and a mesh or a match must not depend on
// the machine. Without FMA both clones round every operation the same way and give the same bits.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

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

// 1 / sqrt(x) for finite x > 0, to within 2 float ulps: the classic bit-level first guess (3.4%
// off at worst) and three Newton steps, which square the error each time. NaN stays NaN.
inline float inverseSqrt(float x) {
  float y = std::bit_cast<float>(0x5f375a86u - (std::bit_cast<std::uint32_t>(x) >> 1));
  for (int i = 0; i < 3; ++i) y *= 1.5f - 0.5f * x * y * y;
  return y;
}
inline double inverseSqrt(double x) {
  return 1 / std::sqrt(x);
}

}  // namespace gridscan::detail
