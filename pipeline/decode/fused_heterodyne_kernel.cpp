// The fused kernel (fused_heterodyne.h), built with -march=x86-64-v4 by pipeline/CMakeLists.txt:
// in a file built for its target, GCC 12 makes clean AVX-512 code of the explicit vectors, where
// inside target_clones it lowers the always-inline helpers for the baseline first and rebuilds
// every blend lane by lane. Only always-inline functions and this file's internal ones are used
// here, so no inline function built for AVX-512 can be linked in place of another file's.
#include "pipeline/decode/fused_heterodyne.h"

#include <immintrin.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "pipeline/decode/simd.h"

namespace gridscan::detail {
namespace {

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // see simd.h

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int kLanes = int(sizeof(Floats) / sizeof(float));
constexpr __mmask16 kAllLanes = 0xffff;

GRIDSCAN_DECODE_INLINE Floats loadFloats(const float* p) {
  Floats v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Frame samples widen in registers (VPMOVZX, VCVTDQ2PS): GCC 12 widens vector-extension lanes of
// 8 or 16 bits one at a time, so the kernel uses intrinsics here. The zero-masking forms with
// every lane kept, because the plain ones trip GCC 12's -Wmaybe-uninitialized on their own
// _mm512_undefined operand.
GRIDSCAN_DECODE_INLINE Floats loadFloats(const std::uint8_t* p) {
  const __m512 x = _mm512_maskz_cvtepi32_ps(
      kAllLanes,
      _mm512_maskz_cvtepu8_epi32(kAllLanes, _mm_loadu_si128(reinterpret_cast<const __m128i*>(p))));
  Floats v;
  std::memcpy(&v, &x, sizeof v);
  return v;
}

GRIDSCAN_DECODE_INLINE Floats loadFloats(const std::uint16_t* p) {
  const __m512 x = _mm512_maskz_cvtepi32_ps(
      kAllLanes, _mm512_maskz_cvtepu16_epi32(
                     kAllLanes, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p))));
  Floats v;
  std::memcpy(&v, &x, sizeof v);
  return v;
}

// The largest of kCount frame rows' samples at pixel u (V = float) or at u..u+15 (V = Floats), the
// same maximum the phase sums would take: for vectors on the samples themselves (VPMAXUB or
// VPMAXUW, on ports the float arithmetic leaves free) and widened once.
template <int kCount, typename V, typename T>
GRIDSCAN_DECODE_INLINE V peakOf(const T* const* rows, int u) {
  if constexpr (std::is_same_v<V, float>) {
    float m = 0;
    for (int n = 0; n < kCount; ++n) m = larger(float(rows[n][u]), m);
    return m;
  } else if constexpr (sizeof(T) == 1) {
    __m128i m = _mm_setzero_si128();
#pragma GCC unroll 32
    for (int n = 0; n < kCount; ++n)
      m = _mm_max_epu8(m, _mm_loadu_si128(reinterpret_cast<const __m128i*>(rows[n] + u)));
    return (Floats)_mm512_maskz_cvtepi32_ps(kAllLanes, _mm512_maskz_cvtepu8_epi32(kAllLanes, m));
  } else {
    __m256i m = _mm256_setzero_si256();
#pragma GCC unroll 32
    for (int n = 0; n < kCount; ++n)
      m = _mm256_max_epu16(m, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows[n] + u)));
    return (Floats)_mm512_maskz_cvtepi32_ps(kAllLanes, _mm512_maskz_cvtepu16_epi32(kAllLanes, m));
  }
}

GRIDSCAN_DECODE_INLINE void storeFloats(float* p, Floats v) {
  std::memcpy(p, &v, sizeof v);
}

GRIDSCAN_DECODE_INLINE float sqrtValue(float x) {
  return std::sqrt(x);
}

// Through an array: GCC vectorises the loop (one VSQRTPS on AVX-512), not lane accesses.
GRIDSCAN_DECODE_INLINE Floats sqrtValue(Floats x) {
  float lanes[kLanes];
  std::memcpy(lanes, &x, sizeof lanes);
  for (float& lane : lanes) lane = std::sqrt(lane);
  std::memcpy(&x, lanes, sizeof x);
  return x;
}

// Whether any lane of a 0 / 1 flag is 1, from its bits.
GRIDSCAN_DECODE_INLINE bool anySet(float flag) {
  return flag != 0;
}

// One VPTESTMD into a mask register: GCC 12 reduces the vector's words through general registers.
GRIDSCAN_DECODE_INLINE bool anySet(Floats flags) {
  const __m512i bits = (__m512i)flags;
  return _mm512_test_epi32_mask(bits, bits) != 0;
}

// Pixel u (V = float) or the 16 from u (V = Floats); `load(row)` gives the row's value(s) there.
// Every expression is the row passes' own (phase_shift.h, temporal_unwrap.h,
// projector_triangulation.h, and FringeDecoder's last pass), in their order.
template <int N, int F, typename V, typename T, typename Load>
GRIDSCAN_DECODE_INLINE void decodePixels(const FusedHeterodyne& f, const T* const* samples,
                                         const float* rx, const float* ry, int u, Load&& load,
                                         V& depth, V& texture, V& confidence) {
  const float scale = 1.0f / float(F);
  // The sums' own peak goes unused (GCC drops its float maxima): peakOf takes it on the samples.
  V s[F], c[F], background{}, modulation{}, unused_peak{};
#pragma GCC unroll 4
  for (int k = 0; k < F; ++k) {
    V sum{};
    s[k] = V{};
    c[k] = V{};
    phaseSums<N>([&](int n) GRIDSCAN_DECODE_LAMBDA { return load(samples[k * N + n]); }, s[k], c[k],
                 sum, unused_peak);
    addModulation(s[k], c[k], sum, 1.0f / N, background, modulation);
  }
  texture = background * scale;
  confidence = sqrtValue(modulation * scale);
  const V zero{}, nan = splat<V>(kNaN);
  const V peak = peakOf<N * F, V>(samples, u);
  const V unmasked = unmaskedFlag(f.mask, texture, confidence, peak);
  if (!anySet(unmasked)) {
    depth = nan;
    return;
  }
  V phase[F];
#pragma GCC unroll 4
  for (int k = 0; k < F; ++k) phase[k] = atan2Approx(s[k], c[k]);
  const V cu = heterodynePixel<F>(*f.plan, phase);
  const V z = columnPixel(*f.triangulation, load(rx), load(ry), cu, f.newton_steps);
  const V in_range =
      ifLessEqual(splat<V>(-0.5f), cu,
                  ifLessEqual(cu, splat<V>(f.extent_u - 0.5f), ifLess(zero, z, z, nan), nan), nan);
  depth = ifLess(zero, unmasked, in_range, nan);
}

template <int N, int F, typename T>
GRIDSCAN_DECODE_INLINE void row(const FusedHeterodyne& f, const T* const* samples, const float* rx,
                                const float* ry, int width, float* __restrict depth,
                                float* __restrict texture, float* __restrict confidence) {
  int u = 0;
  for (; u + kLanes <= width; u += kLanes) {
    Floats d, t, c;
    decodePixels<N, F>(
        f, samples, rx, ry, u, [&](auto p) GRIDSCAN_DECODE_LAMBDA { return loadFloats(p + u); }, d,
        t, c);
    storeFloats(depth + u, d);
    storeFloats(texture + u, t);
    storeFloats(confidence + u, c);
  }
  for (; u < width; ++u)
    decodePixels<N, F>(
        f, samples, rx, ry, u, [&](auto p) GRIDSCAN_DECODE_LAMBDA { return float(p[u]); }, depth[u],
        texture[u], confidence[u]);
}

template <typename T>
void fusedRow(const FusedHeterodyne& f, const T* const* samples, const float* rx, const float* ry,
              int width, float* __restrict depth, float* __restrict texture,
              float* __restrict confidence) {
  withCount<3, kMaxFusedSteps>(f.steps, [&](auto n) GRIDSCAN_DECODE_LAMBDA {
    withCount<2, 4>(f.frequencies, [&](auto k) GRIDSCAN_DECODE_LAMBDA {
      row<n, k>(f, samples, rx, ry, width, depth, texture, confidence);
    });
  });
}

#pragma GCC diagnostic pop

}  // namespace

void fusedHeterodyneRowX86V4(const FusedHeterodyne& f, const std::uint8_t* const* samples,
                             const float* rx, const float* ry, int width, float* depth,
                             float* texture, float* confidence) {
  fusedRow(f, samples, rx, ry, width, depth, texture, confidence);
}

void fusedHeterodyneRowX86V4(const FusedHeterodyne& f, const std::uint16_t* const* samples,
                             const float* rx, const float* ry, int width, float* depth,
                             float* texture, float* confidence) {
  fusedRow(f, samples, rx, ry, width, depth, texture, confidence);
}

}  // namespace gridscan::detail
