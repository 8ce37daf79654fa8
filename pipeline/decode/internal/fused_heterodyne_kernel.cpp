// The fused kernel (fused_heterodyne.h), built with -march=x86-64-v4 by pipeline/CMakeLists.txt:
// in a file built for its target, GCC 12 makes clean AVX-512 code of the explicit vectors, where
// inside target_clones it lowers the always-inline helpers for the baseline first and rebuilds
// every blend lane by lane. Only always-inline functions and this file's internal ones are used
// here, so no inline function built for AVX-512 can be linked in place of another file's.
#include "pipeline/decode/internal/fused_heterodyne.h"

#include <immintrin.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "pipeline/decode/internal/simd.h"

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
GRIDSCAN_DECODE_INLINE Floats asFloats(__m128i bytes) {
  return (Floats)_mm512_maskz_cvtepi32_ps(kAllLanes, _mm512_maskz_cvtepu8_epi32(kAllLanes, bytes));
}

GRIDSCAN_DECODE_INLINE Floats asFloats(__m256i words) {
  return (Floats)_mm512_maskz_cvtepi32_ps(kAllLanes, _mm512_maskz_cvtepu16_epi32(kAllLanes, words));
}

GRIDSCAN_DECODE_INLINE Floats loadFloats(const std::uint8_t* p) {
  return asFloats(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

GRIDSCAN_DECODE_INLINE Floats loadFloats(const std::uint16_t* p) {
  return asFloats(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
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
    return asFloats(m);
  } else {
    __m256i m = _mm256_setzero_si256();
#pragma GCC unroll 32
    for (int n = 0; n < kCount; ++n)
      m = _mm256_max_epu16(m, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(rows[n] + u)));
    return asFloats(m);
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

// The depth of pixel u (V = float) or of the 16 from u once its mean A `texture`, RMS B
// `confidence` and largest sample `peak` are known; `load(row)` gives the row's value(s) there and
// `phaseOf(k)` frequency k's wrapped phase, asked only when a pixel passes the masks. Every
// expression is the row passes' own (phase_shift.h, temporal_unwrap.h,
// projector_triangulation.h, and FringeDecoder's last pass), in their order.
template <int F, typename V, typename Load, typename Phase>
GRIDSCAN_DECODE_INLINE V depthOf(const FusedHeterodyne& f, V texture, V confidence, V peak,
                                 const float* rx, const float* ry, Load&& load, Phase&& phaseOf) {
  const V zero{}, nan = splat<V>(kNaN);
  const V unmasked = unmaskedFlag(f.mask, texture, confidence, peak);
  if (!anySet(unmasked)) return nan;
  V phase[F];
#pragma GCC unroll 4
  for (int k = 0; k < F; ++k) phase[k] = phaseOf(k);
  const V cu = heterodynePixel<F>(*f.plan, phase);
  const V z = columnPixel(*f.triangulation, load(rx), load(ry), cu, f.newton_steps);
  // The last pass's depth > 0 is columnPixel's own: its depth is positive or NaN.
  const V in_range =
      ifLessEqual(splat<V>(-0.5f), cu, ifLessEqual(cu, splat<V>(f.extent_u - 0.5f), z, nan), nan);
  return ifLess(zero, unmasked, in_range, nan);
}

// Pixel u (V = float) or the 16 from u, from the samples in float.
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
  depth = depthOf<F>(f, texture, confidence, peakOf<N * F, V>(samples, u), rx, ry, load,
                     [&](int k) GRIDSCAN_DECODE_LAMBDA { return atan2Approx(s[k], c[k]); });
}

// Lanes [16 h, 16 h + 16) of 32 16-bit integers, as float.
GRIDSCAN_DECODE_INLINE Floats halfAsFloats(__m512i words, int h) {
  const __m256i half = h == 0 ? _mm512_maskz_extracti64x4_epi64(0xff, words, 0)
                              : _mm512_maskz_extracti64x4_epi64(0xff, words, 1);
  return (Floats)_mm512_maskz_cvtepi32_ps(kAllLanes, _mm512_maskz_cvtepi16_epi32(kAllLanes, half));
}

// 8-bit frames in 4 steps, the usual case, 32 pixels at a time: for N = 4 S and C are differences
// of samples (I1 - I3, I0 - I2) and A and B^2 sums of them and of their squares, so they are
// integers, exact in 16- and 32-bit lanes (|S|, |C| <= 255, S^2 + C^2 summed over four frequencies
// < 2^24). The float sums compute the same exact values, so every result is the same to the bit,
// and only pixels that pass the masks convert S and C to float. Returns the first pixel not done.
template <int F>
GRIDSCAN_DECODE_INLINE int rowOf4Steps8Bit(const FusedHeterodyne& f,
                                           const std::uint8_t* const* samples, const float* rx,
                                           const float* ry, int width, float* __restrict depth,
                                           float* __restrict texture,
                                           float* __restrict confidence) {
  constexpr __mmask32 kAllWords = 0xffffffff;
  const float quarter_scale = 0.25f * (1.0f / float(F));
  // VPUNPCK{L,H}WD pair S and C within 128-bit lanes: the low half holds pixels 0-3 of each
  // lane's 8, the high half 4-7. These gather pixels 0-15 and 16-31 back in order.
  const __m512i order[2] = {
      _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23),
      _mm512_setr_epi32(8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31)};
  int u = 0;
  for (; u + 2 * kLanes <= width; u += 2 * kLanes) {
    __m512i s[F], c[F], total = _mm512_setzero_si512();
    __m512i squares_low = _mm512_setzero_si512(), squares_high = _mm512_setzero_si512();
    __m256i peak = _mm256_setzero_si256();
#pragma GCC unroll 4
    for (int k = 0; k < F; ++k) {
      __m512i x[4];
#pragma GCC unroll 4
      for (int n = 0; n < 4; ++n) {
        const __m256i bytes =
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(samples[k * 4 + n] + u));
        peak = _mm256_max_epu8(peak, bytes);
        x[n] = _mm512_maskz_cvtepu8_epi16(kAllWords, bytes);
      }
      s[k] = _mm512_sub_epi16(x[1], x[3]);
      c[k] = _mm512_sub_epi16(x[0], x[2]);
      total = _mm512_add_epi16(
          total, _mm512_add_epi16(_mm512_add_epi16(x[0], x[1]), _mm512_add_epi16(x[2], x[3])));
      const __m512i low = _mm512_unpacklo_epi16(s[k], c[k]),
                    high = _mm512_unpackhi_epi16(s[k], c[k]);
      squares_low = _mm512_add_epi32(squares_low, _mm512_madd_epi16(low, low));
      squares_high = _mm512_add_epi32(squares_high, _mm512_madd_epi16(high, high));
    }
#pragma GCC unroll 2
    for (int h = 0; h < 2; ++h) {
      const int at = u + h * kLanes;
      const Floats squares = (Floats)_mm512_maskz_cvtepi32_ps(
          kAllLanes, _mm512_permutex2var_epi32(squares_low, order[h], squares_high));
      // x * (0.25 * scale) rounds as (x * 0.25) * scale, the float sums' order: a power of two.
      const Floats t = halfAsFloats(total, h) * quarter_scale;
      const Floats b = sqrtValue(squares * quarter_scale);
      const Floats p =
          asFloats(h == 0 ? _mm256_extracti128_si256(peak, 0) : _mm256_extracti128_si256(peak, 1));
      const Floats d = depthOf<F>(
          f, t, b, p, rx, ry,
          [&](const float* row) GRIDSCAN_DECODE_LAMBDA { return loadFloats(row + at); },
          [&](int k) GRIDSCAN_DECODE_LAMBDA {
            return atan2Approx(halfAsFloats(s[k], h), halfAsFloats(c[k], h));
          });
      storeFloats(depth + at, d);
      storeFloats(texture + at, t);
      storeFloats(confidence + at, b);
    }
  }
  return u;
}

template <int N, int F, typename T>
GRIDSCAN_DECODE_INLINE void row(const FusedHeterodyne& f, const T* const* samples, const float* rx,
                                const float* ry, int width, float* __restrict depth,
                                float* __restrict texture, float* __restrict confidence) {
  int u = 0;
  if constexpr (N == 4 && std::is_same_v<T, std::uint8_t>)
    u = rowOf4Steps8Bit<F>(f, samples, rx, ry, width, depth, texture, confidence);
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
