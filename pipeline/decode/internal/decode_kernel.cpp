// The decoder's kernel (decode_kernel.h), compiled once per Highway target by foreach_target.h.
// SVE is left out (its sizeless vectors cannot be HwyFloats' member), and so are the targets that
// add nothing here beside their neighbours (SSSE3 below SSE4, AVX3_DL above AVX3).
#define HWY_DISABLED_TARGETS \
  (HWY_SSSE3 | HWY_AVX3_DL | HWY_SVE | HWY_SVE2 | HWY_SVE_256 | HWY_SVE2_128)
// The per-pixel templates (*.inc) come into each target's namespace below, and not into
// gridscan::detail as the headers would put them: argument-dependent lookup finds a template there
// through the plan types too, and every call would be ambiguous.
#define GRIDSCAN_DECODE_PIXEL_PER_TARGET

#include "pipeline/decode/internal/decode_kernel.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <limits>

#include "pipeline/core/error.h"
#include "pipeline/decode/decode_options.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "pipeline/decode/internal/decode_kernel.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include "pipeline/decode/internal/hwy_floats-inl.h"

HWY_BEFORE_NAMESPACE();
namespace gridscan::detail::HWY_NAMESPACE {

#pragma GCC diagnostic push
// HwyFloats values (64 bytes on AVX-512) pass between always-inlined functions only, so no ABI is
// crossed, which -Wpsabi warns of.
#pragma GCC diagnostic ignored "-Wpsabi"
// In this order, each using the ones before it.
// clang-format off
#include "pipeline/decode/internal/simd_pixel.inc"
#include "pipeline/decode/internal/phase_pixel.inc"
#include "pipeline/decode/internal/unwrap_pixel.inc"
#include "pipeline/decode/internal/triangulation_pixel.inc"
// clang-format on

template <typename T>
HWY_INLINE HwyFloats loadSamples(const T* p) {
  const FloatTag d;
  return {hn::ConvertTo(
      d, hn::PromoteTo(hn::RebindToSigned<FloatTag>(), hn::LoadU(hn::Rebind<T, FloatTag>(), p)))};
}

HWY_INLINE HwyFloats loadFloats(const float* p) {
  return {hn::LoadU(FloatTag(), p)};
}

// A row is decoded a span of kSpan pixels at a time in two passes: the phase pass over every vector
// (the sums, A, B and the peak, all that the masks need), then the unwrapping pass, which does the
// atan2s, the codec's unwrapping and the triangulation for the vectors the masks leave a pixel in.
// Split so, each pass is compiled once per step count or once per codec, not once per pair of
// them; what the phase pass leaves for the other stays in L1.
constexpr int kSpan = 128;                             // pixels, a multiple of every target's lanes
constexpr int kMaxGroups = 2 * kMaxKernelFrequencies;  // phase frequencies of both axes
constexpr int kMaxRows = kMaxFusedSteps * kMaxGroups + 2 * (kMaxKernelGrayBits + 1);

struct Span {
  alignas(64) float s[kMaxGroups][kSpan];
  alignas(64) float c[kMaxGroups][kSpan];
  alignas(64) float a[kSpan];
  alignas(64) float b[kSpan];
  alignas(64) float peak[kSpan];
  bool live[kSpan];  // per vector: a pixel the masks leave
};

// 8-bit frames in 4 steps, the usual case, in 32-bit integer lanes: S = I1 - I3 and C = I0 - I2
// are differences of samples, A and B^2 sums of them and of their squares, all integers that the
// lanes and float hold exactly (|S|, |C| <= 255, B^2 over eight frequencies below 2^24), so these
// are the float sums' values to the bit; (x * 0.25) * scale rounds as x * (0.25 * scale), 0.25
// being a power of two. The integer adds and maxima replace a conversion of every sample to float.
HWY_INLINE void integerSums(const std::uint8_t* const* samples, int groups, int u, int o,
                            Span& span, HwyFloats& a, HwyFloats& b, HwyFloats& peak) {
  const FloatTag d;
  const hn::RebindToSigned<FloatTag> di;
  const hn::Rebind<std::uint8_t, FloatTag> d8;
  auto total = hn::Zero(di), squares = hn::Zero(di), top = hn::Zero(di);
  for (int k = 0; k < groups; ++k) {
    decltype(total) x[4];
#pragma GCC unroll 4
    for (int n = 0; n < 4; ++n) x[n] = hn::PromoteTo(di, hn::LoadU(d8, samples[k * 4 + n] + u));
    const auto sk = hn::Sub(x[1], x[3]), ck = hn::Sub(x[0], x[2]);
    total = hn::Add(total, hn::Add(hn::Add(x[0], x[1]), hn::Add(x[2], x[3])));
    squares = hn::Add(squares, hn::Add(hn::Mul(sk, sk), hn::Mul(ck, ck)));
    top = hn::Max(top, hn::Max(hn::Max(x[0], x[1]), hn::Max(x[2], x[3])));
    hn::Store(hn::ConvertTo(d, sk), d, span.s[k] + o);
    hn::Store(hn::ConvertTo(d, ck), d, span.c[k] + o);
  }
  const float quarter_scale = 0.25f * (1.0f / float(groups));
  a = HwyFloats(hn::ConvertTo(d, total)) * quarter_scale;
  b = sqrtValue(HwyFloats(hn::ConvertTo(d, squares)) * quarter_scale);
  peak = hn::ConvertTo(d, top);
}

// The phase pass over `vectors` vectors from u: S and C of each of the `groups` phase frequencies
// (samples[k * N + n]: frequency k, step n), A, B and the peak (of the Gray frames after them
// too) into `span`, and which vectors the masks leave a pixel in. The expressions are the row
// passes' (phase_pixel.inc), in their order.
template <int N, typename T>
void phaseSpan(const KernelPlan& f, const T* const* samples, int u, int vectors, Span& span) {
  const int lanes = int(hn::Lanes(FloatTag()));
  const int groups = f.frequencies * f.axes, gray_frames = f.gray_frames[0] + f.gray_frames[1];
  const T* const* gray = samples + N * groups;
  const float scale = 1.0f / float(groups);
  for (int i = 0; i < vectors; ++i, u += lanes) {
    const int o = i * lanes;
    HwyFloats a, b, peak;
    if constexpr (N == 4 && sizeof(T) == 1) {
      integerSums(samples, groups, u, o, span, a, b, peak);
    } else {
      HwyFloats background, modulation;
      for (int k = 0; k < groups; ++k) {
        HwyFloats x[N], s, c, sum;
#pragma GCC unroll 8
        for (int n = 0; n < N; ++n) x[n] = loadSamples(samples[k * N + n] + u);
        phaseSums<N>([&](int n) HWY_ATTR { return x[n]; }, s, c, sum, peak);
        addModulation(s, c, sum, 1.0f / N, background, modulation);
        hn::Store(s.v, FloatTag(), span.s[k] + o);
        hn::Store(c.v, FloatTag(), span.c[k] + o);
      }
      a = background * scale;
      b = sqrtValue(modulation * scale);
    }
    for (int k = 0; k < gray_frames; ++k) {
      const HwyFloats x = loadSamples(gray[k] + u);
      peak = ifLess(x, peak, peak, x);
    }
    hn::Store(a.v, FloatTag(), span.a + o);
    hn::Store(b.v, FloatTag(), span.b + o);
    hn::Store(peak.v, FloatTag(), span.peak + o);
    span.live[i] = anySet(HwyFloats() < unmaskedFlag(f.mask, a, b, peak));
  }
}

// Adds the pixels of the lanes `in_row` per DecodeStatus to counts[status], by the tests and in
// the order of FringeDecoder's last pass: each count is of a union of masks less the union before.
// `undecoded`: the lanes whose coordinate is NaN; z is the in-range depth, NaN where masked.
// kWhole: every lane is in the row, and in_row goes unused.
template <bool kWhole>
HWY_INLINE void countStatus(const KernelPlan& f, HwyMask in_row, HwyFloats a, HwyFloats b,
                            HwyFloats peak, HwyMask undecoded, HwyFloats z, std::size_t* counts) {
  const auto lanes = [&](HwyMask m) HWY_ATTR {
    if constexpr (kWhole)
      return m;
    else
      return in_row & m;
  };
  const HwyMask saturated = lanes(peak >= splatFloats(f.mask.saturation));
  const HwyMask dark = saturated | lanes(a < splatFloats(f.mask.dark));
  const HwyMask masked = dark | lanes(b < splatFloats(f.mask.modulation));
  const HwyMask inconsistent = masked | lanes(undecoded);
  const HwyMask invalid = inconsistent | lanes(isNaN(z));
  const std::size_t n[5] = {countSet(saturated), countSet(dark), countSet(masked),
                            countSet(inconsistent), countSet(invalid)};
  counts[std::size_t(DecodeStatus::kValid)] +=
      (kWhole ? hn::Lanes(FloatTag()) : countSet(in_row)) - n[4];
  counts[1] += n[0];
  for (std::size_t k = 1; k < 5; ++k) counts[k + 1] += n[k] - n[k - 1];
}

// An axis' projector coordinate of a vector by the codec, from the phase pass's S and C of its
// frequencies (from `first`) at o and, for the Gray code, its Gray frames' samples at u,
// thresholded against the vector's A and B.
template <PatternCodec kCodec, int F, typename T>
HWY_INLINE HwyFloats coordinate(const TemporalUnwrap& unwrap, const Span& span, int first, int o,
                                const T* const* gray, int u, HwyFloats a, HwyFloats b) {
  HwyFloats phase[F];
#pragma GCC unroll 4
  for (int k = 0; k < F; ++k)
    phase[k] = atan2Approx(loadFloats(span.s[first + k] + o), loadFloats(span.c[first + k] + o));
  if constexpr (kCodec == PatternCodec::kHeterodyne) {
    return heterodynePixel<F>(unwrap.heterodynePlan(), phase);
  } else if constexpr (kCodec == PatternCodec::kNumberTheoretic) {
    return numberTheoreticPixel<F>(unwrap.numberTheoreticPlan(), phase);
  } else {
    const int bits = unwrap.grayBits();
    HwyFloats order, binary, unclear;
    for (int k = 0; k < bits; ++k)
      addGrayBit(loadSamples(gray[k] + u), a, b, order, binary, unclear);
    return grayPixel(unwrap.periods()[0], phase[0], loadSamples(gray[bits] + u), a, b, order,
                     binary, unclear);
  }
}

// The unwrapping pass over the phase pass's `vectors` vectors from u: depth, texture and
// confidence (rx, ry and the outputs start at u; `gray`, the Gray frame rows, at 0); `counts`,
// when not null, gets the first `in_row_lanes` lanes of each vector per status. Every expression
// is the row passes' own (temporal_unwrap.h, projector_triangulation.h through the *.inc files,
// and FringeDecoder's last pass), in their order.
template <PatternCodec kCodec, int F, int kAxes, typename T>
void unwrapSpan(const KernelPlan& f, const Span& span, const T* const* gray, int u, int vectors,
                const float* rx, const float* ry, float* depth, float* texture, float* confidence,
                int in_row_lanes, std::size_t* counts) {
  const int lanes = int(hn::Lanes(FloatTag()));
  const HwyMask in_row = firstLanes(in_row_lanes);
  // Counted in registers (the outputs' vector stores may alias `counts`) and added once.
  std::size_t tally[6] = {};
  const HwyFloats zero{}, nan = splatFloats(std::numeric_limits<float>::quiet_NaN());
  for (int i = 0; i < vectors; ++i, u += lanes) {
    const int o = i * lanes;
    const HwyFloats a = loadFloats(span.a + o), b = loadFloats(span.b + o);
    const HwyFloats peak = loadFloats(span.peak + o);
    HwyFloats z = nan, cu = nan, cv = nan;
    if (span.live[i]) {
      cu = coordinate<kCodec, F>(*f.unwrap[0], span, 0, o, gray, u, a, b);
      const HwyFloats x = loadFloats(rx + o), y = loadFloats(ry + o);
      HwyFloats in_range;
      if constexpr (kAxes == 1) {
        in_range = columnPixel(*f.triangulation, x, y, cu, f.newton_steps);
      } else {
        cv = coordinate<kCodec, F>(*f.unwrap[1], span, F, o, gray + f.gray_frames[0], u, a, b);
        in_range = projectorPixel(*f.triangulation, x, y, cu, cv, f.newton_steps);
        in_range =
            ifLessEqual(splatFloats(-0.5f), cv,
                        ifLessEqual(cv, splatFloats(f.extent[1] - 0.5f), in_range, nan), nan);
      }
      // The last pass's depth > 0 is the triangulation's own: its depth is positive or NaN.
      in_range = ifLessEqual(splatFloats(-0.5f), cu,
                             ifLessEqual(cu, splatFloats(f.extent[0] - 0.5f), in_range, nan), nan);
      z = ifLess(zero, unmaskedFlag(f.mask, a, b, peak), in_range, nan);
    }
    HwyMask undecoded = isNaN(cu);
    if constexpr (kAxes == 2) undecoded = undecoded | isNaN(cv);
    if (counts && in_row_lanes == lanes)
      countStatus<true>(f, in_row, a, b, peak, undecoded, z, tally);
    else if (counts)
      countStatus<false>(f, in_row, a, b, peak, undecoded, z, tally);
    hn::StoreU(z.v, FloatTag(), depth + o);
    hn::StoreU(a.v, FloatTag(), texture + o);
    hn::StoreU(b.v, FloatTag(), confidence + o);
  }
  if (counts)
    for (int k = 0; k < 6; ++k) counts[k] += tally[k];
}

template <typename T>
using PhaseFunction = void (*)(const KernelPlan&, const T* const*, int, int, Span&);
template <typename T>
using UnwrapFunction = void (*)(const KernelPlan&, const Span&, const T* const*, int, int,
                                const float*, const float*, float*, float*, float*, int,
                                std::size_t*);

template <typename T>
PhaseFunction<T> phaseFunction(int steps) {
  switch (steps) {
    case 3:
      return &phaseSpan<3, T>;
    case 4:
      return &phaseSpan<4, T>;
    case 5:
      return &phaseSpan<5, T>;
    case 6:
      return &phaseSpan<6, T>;
    case 7:
      return &phaseSpan<7, T>;
    default:
      return &phaseSpan<8, T>;
  }
}

template <PatternCodec kCodec, int kAxes, typename T>
UnwrapFunction<T> unwrapOfCodec(int frequencies) {
  if constexpr (kCodec == PatternCodec::kGrayPhase) {
    return &unwrapSpan<kCodec, 1, kAxes, T>;
  } else {
    switch (frequencies) {
      case 2:
        return &unwrapSpan<kCodec, 2, kAxes, T>;
      case 3:
        return &unwrapSpan<kCodec, 3, kAxes, T>;
      default:
        return &unwrapSpan<kCodec, 4, kAxes, T>;
    }
  }
}

template <int kAxes, typename T>
UnwrapFunction<T> unwrapOfAxes(const KernelPlan& f) {
  switch (f.unwrap[0]->codec()) {
    case PatternCodec::kHeterodyne:
      return unwrapOfCodec<PatternCodec::kHeterodyne, kAxes, T>(f.frequencies);
    case PatternCodec::kNumberTheoretic:
      return unwrapOfCodec<PatternCodec::kNumberTheoretic, kAxes, T>(f.frequencies);
    default:
      return unwrapOfCodec<PatternCodec::kGrayPhase, kAxes, T>(f.frequencies);
  }
}

template <typename T>
UnwrapFunction<T> unwrapFunction(const KernelPlan& f) {
  return f.axes == 1 ? unwrapOfAxes<1, T>(f) : unwrapOfAxes<2, T>(f);
}

template <typename T>
void decodeRow(const KernelPlan& f, const T* const* samples, const float* rx, const float* ry,
               int width, float* depth, float* texture, float* confidence, std::size_t* counts) {
  const PhaseFunction<T> phase = phaseFunction<T>(f.steps);
  const UnwrapFunction<T> unwrap = unwrapFunction<T>(f);
  const int phase_rows = f.steps * f.frequencies * f.axes;
  const int lanes = int(hn::Lanes(FloatTag()));
  Span span;
  const int whole = width - width % lanes;
  for (int u = 0; u < whole; u += kSpan) {
    const int vectors = std::min(kSpan, whole - u) / lanes;
    phase(f, samples, u, vectors, span);
    unwrap(f, span, samples + phase_rows, u, vectors, rx + u, ry + u, depth + u, texture + u,
           confidence + u, lanes, counts);
  }
  if (whole < width) {
    // The last pixels through copies a vector long, zero beyond the row (dark, so without depth).
    constexpr int kMaxLanes = int(HWY_LANES(float));
    const int n = std::min(width - whole, kMaxLanes);  // less than a vector, as GCC cannot tell
    const int rows = phase_rows + f.gray_frames[0] + f.gray_frames[1];
    T staged[kMaxRows][kMaxLanes] = {};
    const T* staged_rows[kMaxRows];
    for (int i = 0; i < rows; ++i) {
      std::copy_n(samples[i] + whole, n, staged[i]);
      staged_rows[i] = staged[i];
    }
    float x[kMaxLanes] = {}, y[kMaxLanes] = {}, d[kMaxLanes], t[kMaxLanes], c[kMaxLanes];
    std::copy_n(rx + whole, n, x);
    std::copy_n(ry + whole, n, y);
    phase(f, staged_rows, 0, 1, span);
    unwrap(f, span, staged_rows + phase_rows, 0, 1, x, y, d, t, c, n, counts);
    std::copy_n(d, n, depth + whole);
    std::copy_n(t, n, texture + whole);
    std::copy_n(c, n, confidence + whole);
  }
}

#pragma GCC diagnostic pop

void Row8(const KernelPlan& f, const std::uint8_t* const* samples, const float* rx, const float* ry,
          int width, float* depth, float* texture, float* confidence, std::size_t* counts) {
  decodeRow(f, samples, rx, ry, width, depth, texture, confidence, counts);
}

void Row16(const KernelPlan& f, const std::uint16_t* const* samples, const float* rx,
           const float* ry, int width, float* depth, float* texture, float* confidence,
           std::size_t* counts) {
  decodeRow(f, samples, rx, ry, width, depth, texture, confidence, counts);
}

std::int64_t Target() {
  return HWY_TARGET;
}

}  // namespace gridscan::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace gridscan::detail {

HWY_EXPORT(Row8);
HWY_EXPORT(Row16);
HWY_EXPORT(Target);

namespace {

// Highway's tables hold the entry that chooses, then one function per target in the order of
// ChosenTarget's mask, then the fallback (EMU128 or SCALAR): a target's index is what
// ChosenTarget::GetIndex gives for a mask of that target alone.
int tableIndex(std::int64_t target) {
  const std::int64_t mask = HWY_CHOSEN_TARGET_SHIFT(target) | HWY_CHOSEN_TARGET_MASK_SCALAR;
  return int(
      hwy::Num0BitsBelowLS1Bit_Nonzero64(std::uint64_t(mask & HWY_CHOSEN_TARGET_MASK_TARGETS)));
}

// Highway's name in lower case, and "scalar" for either portable fallback (EMU128, SCALAR).
std::string targetName(std::int64_t target) {
  if (target == HWY_EMU128) return "scalar";
  std::string name = hwy::TargetName(target);
  for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
  return name;
}

// This build's targets, best (lowest bit) first, and those this CPU runs (a fallback runs
// anywhere).
std::vector<std::int64_t> targets(bool runnable_only) {
  const std::int64_t runs = hwy::SupportedTargets() | HWY_EMU128 | HWY_SCALAR;
  std::vector<std::int64_t> list;
  for (std::int64_t left = HWY_TARGETS; left != 0; left &= left - 1) {
    const std::int64_t target = left & -left;
    if (!runnable_only || (runs & target) != 0) list.push_back(target);
  }
  return list;
}

std::string joinedNames(const std::vector<std::int64_t>& list) {
  std::string text;
  for (std::int64_t target : list) text += (text.empty() ? "" : ", ") + targetName(target);
  return text;
}

}  // namespace

bool kernelSupports(const TemporalUnwrap& unwrap, int steps) {
  const int frequencies = unwrap.frequencies();
  const bool codec = unwrap.codec() == PatternCodec::kGrayPhase
                         ? frequencies == 1 && unwrap.grayBits() <= kMaxKernelGrayBits
                         : frequencies >= 2 && frequencies <= kMaxKernelFrequencies;
  return codec && steps >= 3 && steps <= kMaxFusedSteps;
}

std::vector<std::string> compiledKernelTargets() {
  std::vector<std::string> names;
  for (std::int64_t target : targets(false)) names.push_back(targetName(target));
  return names;
}

std::vector<std::string> runnableKernelTargets() {
  std::vector<std::string> names;
  for (std::int64_t target : targets(true)) names.push_back(targetName(target));
  return names;
}

int resolveKernelTarget(std::string_view name, std::string_view what) {
  std::string chosen(name), source(what);
  if (chosen.empty()) {
    const char* variable = std::getenv("GRIDSCAN_DECODE_TARGET");
    chosen = variable ? variable : "";
    source = "GRIDSCAN_DECODE_TARGET";
  }
  if (chosen.empty()) return kBestTarget;
  const std::vector<std::int64_t> compiled = targets(false), runnable = targets(true);
  const auto named = [&](std::int64_t target) { return targetName(target) == chosen; };
  const auto found = std::find_if(compiled.begin(), compiled.end(), named);
  if (found == compiled.end())
    throw Error("decode target \"" + chosen + "\" (" + source +
                ") is not one of this build's: " + joinedNames(compiled));
  if (std::find_if(runnable.begin(), runnable.end(), named) == runnable.end())
    throw Error("decode target \"" + chosen + "\" (" + source +
                ") is not one this CPU runs; it runs " + joinedNames(runnable));
  return tableIndex(*found);
}

std::string kernelTargetName(int target) {
  return targetName(target == kBestTarget ? HWY_DYNAMIC_DISPATCH(Target)()
                                          : HWY_DISPATCH_TABLE(Target)[target]());
}

void kernelRow(int target, const KernelPlan& f, const std::uint8_t* const* samples, const float* rx,
               const float* ry, int width, float* depth, float* texture, float* confidence,
               std::size_t* counts) {
  (target == kBestTarget ? HWY_DYNAMIC_DISPATCH(Row8) : *HWY_DISPATCH_TABLE(Row8)[target])(
      f, samples, rx, ry, width, depth, texture, confidence, counts);
}

void kernelRow(int target, const KernelPlan& f, const std::uint16_t* const* samples,
               const float* rx, const float* ry, int width, float* depth, float* texture,
               float* confidence, std::size_t* counts) {
  (target == kBestTarget ? HWY_DYNAMIC_DISPATCH(Row16) : *HWY_DISPATCH_TABLE(Row16)[target])(
      f, samples, rx, ry, width, depth, texture, confidence, counts);
}

}  // namespace gridscan::detail
#endif  // HWY_ONCE
