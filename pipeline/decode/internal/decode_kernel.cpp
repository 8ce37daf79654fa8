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

// 8-bit frames in 4 steps, the usual case, in 32-bit integer lanes: S = I1 - I3 and C = I0 - I2
// are differences of samples, A and B^2 sums of them and of their squares, all integers that the
// lanes and float hold exactly (|S|, |C| <= 255, B^2 over four frequencies below 2^24), so these
// are the float sums' values to the bit; (x * 0.25) * scale rounds as x * (0.25 * scale), 0.25
// being a power of two. The integer adds and maxima replace a conversion of every sample to float.
template <int F>
HWY_INLINE void integerSums(const std::uint8_t* const* samples, int u, HwyFloats (&s)[F],
                            HwyFloats (&c)[F], HwyFloats& a, HwyFloats& b, HwyFloats& peak) {
  const FloatTag d;
  const hn::RebindToSigned<FloatTag> di;
  const hn::Rebind<std::uint8_t, FloatTag> d8;
  auto total = hn::Zero(di), squares = hn::Zero(di), top = hn::Zero(di);
#pragma GCC unroll 4
  for (int k = 0; k < F; ++k) {
    decltype(total) x[4];
#pragma GCC unroll 4
    for (int n = 0; n < 4; ++n) x[n] = hn::PromoteTo(di, hn::LoadU(d8, samples[k * 4 + n] + u));
    const auto sk = hn::Sub(x[1], x[3]), ck = hn::Sub(x[0], x[2]);
    total = hn::Add(total, hn::Add(hn::Add(x[0], x[1]), hn::Add(x[2], x[3])));
    squares = hn::Add(squares, hn::Add(hn::Mul(sk, sk), hn::Mul(ck, ck)));
    top = hn::Max(top, hn::Max(hn::Max(x[0], x[1]), hn::Max(x[2], x[3])));
    s[k] = hn::ConvertTo(d, sk);
    c[k] = hn::ConvertTo(d, ck);
  }
  const float quarter_scale = 0.25f * (1.0f / float(F));
  a = HwyFloats(hn::ConvertTo(d, total)) * quarter_scale;
  b = sqrtValue(HwyFloats(hn::ConvertTo(d, squares)) * quarter_scale);
  peak = hn::ConvertTo(d, top);
}

// Adds the pixels of the lanes `in_row` per DecodeStatus to counts[status], by the tests and in
// the order of FringeDecoder's last pass: each count is of a union of masks less the union before.
// cu and z are NaN when the lanes are masked; z is the in-range depth. kWhole: every lane is in
// the row, and in_row goes unused.
template <bool kWhole>
HWY_INLINE void countStatus(const KernelPlan& f, HwyMask in_row, HwyFloats a, HwyFloats b,
                            HwyFloats peak, HwyFloats cu, HwyFloats z, std::size_t* counts) {
  const auto lanes = [&](HwyMask m) HWY_ATTR {
    if constexpr (kWhole)
      return m;
    else
      return in_row & m;
  };
  const HwyMask saturated = lanes(peak >= splatFloats(f.mask.saturation));
  const HwyMask dark = saturated | lanes(a < splatFloats(f.mask.dark));
  const HwyMask masked = dark | lanes(b < splatFloats(f.mask.modulation));
  const HwyMask inconsistent = masked | lanes(isNaN(cu));
  const HwyMask invalid = inconsistent | lanes(isNaN(z));
  const std::size_t n[5] = {countSet(saturated), countSet(dark), countSet(masked),
                            countSet(inconsistent), countSet(invalid)};
  counts[std::size_t(DecodeStatus::kValid)] +=
      (kWhole ? hn::Lanes(FloatTag()) : countSet(in_row)) - n[4];
  counts[1] += n[0];
  for (std::size_t k = 1; k < 5; ++k) counts[k + 1] += n[k] - n[k - 1];
}

// One vector of pixels from u: every expression is the row passes' own (phase_shift.h,
// temporal_unwrap.h, projector_triangulation.h through the *.inc files, and FringeDecoder's last
// pass), in their order. `counts`, when not null, gets the lanes `in_row` per status (kWhole: all).
template <int N, int F, bool kWhole, typename T>
HWY_INLINE void decodeBlock(const KernelPlan& f, const T* const* samples, int u, const float* rx,
                            const float* ry, float* depth, float* texture, float* confidence,
                            HwyMask in_row, std::size_t* counts) {
  HwyFloats s[F], c[F], a, b, peak;
  if constexpr (N == 4 && sizeof(T) == 1) {
    integerSums<F>(samples, u, s, c, a, b, peak);
  } else {
    const float scale = 1.0f / float(F);
    HwyFloats background, modulation;
#pragma GCC unroll 4
    for (int k = 0; k < F; ++k) {
      HwyFloats x[N], sum;
#pragma GCC unroll 8
      for (int n = 0; n < N; ++n) x[n] = loadSamples(samples[k * N + n] + u);
      phaseSums<N>([&](int n) HWY_ATTR { return x[n]; }, s[k], c[k], sum, peak);
      addModulation(s[k], c[k], sum, 1.0f / N, background, modulation);
    }
    a = background * scale;
    b = sqrtValue(modulation * scale);
  }
  const HwyFloats zero{}, nan = splatFloats(std::numeric_limits<float>::quiet_NaN());
  const HwyFloats unmasked = unmaskedFlag(f.mask, a, b, peak);
  HwyFloats z = nan, cu = nan;
  if (anySet(zero < unmasked)) {
    HwyFloats phase[F];
#pragma GCC unroll 4
    for (int k = 0; k < F; ++k) phase[k] = atan2Approx(s[k], c[k]);
    cu = heterodynePixel<F>(*f.plan, phase);
    const HwyFloats column =
        columnPixel(*f.triangulation, loadFloats(rx), loadFloats(ry), cu, f.newton_steps);
    // The last pass's depth > 0 is columnPixel's own: its depth is positive or NaN.
    const HwyFloats in_range = ifLessEqual(
        splatFloats(-0.5f), cu, ifLessEqual(cu, splatFloats(f.extent_u - 0.5f), column, nan), nan);
    z = ifLess(zero, unmasked, in_range, nan);
  }
  if (counts) countStatus<kWhole>(f, in_row, a, b, peak, cu, z, counts);
  hn::StoreU(z.v, FloatTag(), depth);
  hn::StoreU(a.v, FloatTag(), texture);
  hn::StoreU(b.v, FloatTag(), confidence);
}

template <typename T, int N, int F>
void rowOf(const KernelPlan& f, const T* const* samples, const float* rx, const float* ry,
           int width, float* depth, float* texture, float* confidence, std::size_t* counts) {
  const int lanes = int(hn::Lanes(FloatTag()));
  const HwyMask all = firstLanes(lanes);
  // Counted here, in registers, and added once.
  std::size_t row_counts[6] = {};
  std::size_t* const tally = counts ? row_counts : nullptr;
  const auto add = [&] {
    if (counts)
      for (int k = 0; k < 6; ++k) counts[k] += row_counts[k];
  };
  int u = 0;
  for (; u + lanes <= width; u += lanes)
    decodeBlock<N, F, true>(f, samples, u, rx + u, ry + u, depth + u, texture + u, confidence + u,
                            all, tally);
  if (u >= width) return add();
  // The last pixels through copies a vector long, zero beyond the row (dark, so without depth).
  constexpr int kMaxLanes = int(HWY_LANES(float));
  const int n = std::min(width - u, kMaxLanes);  // less than a vector, as GCC cannot tell
  T staged[N * F][kMaxLanes] = {};
  const T* rows[N * F];
  for (int i = 0; i < N * F; ++i) {
    std::copy_n(samples[i] + u, n, staged[i]);
    rows[i] = staged[i];
  }
  float x[kMaxLanes] = {}, y[kMaxLanes] = {}, d[kMaxLanes], t[kMaxLanes], c[kMaxLanes];
  std::copy_n(rx + u, n, x);
  std::copy_n(ry + u, n, y);
  decodeBlock<N, F, false>(f, rows, 0, x, y, d, t, c, firstLanes(n), tally);
  std::copy_n(d, n, depth + u);
  std::copy_n(t, n, texture + u);
  std::copy_n(c, n, confidence + u);
  add();
}

template <typename T>
using RowFunction = void (*)(const KernelPlan&, const T* const*, const float*, const float*, int,
                             float*, float*, float*, std::size_t*);

template <typename T, int N>
RowFunction<T> rowOfSteps(int frequencies) {
  switch (frequencies) {
    case 2:
      return &rowOf<T, N, 2>;
    case 3:
      return &rowOf<T, N, 3>;
    default:
      return &rowOf<T, N, 4>;
  }
}

template <typename T>
RowFunction<T> rowFunction(int steps, int frequencies) {
  switch (steps) {
    case 3:
      return rowOfSteps<T, 3>(frequencies);
    case 4:
      return rowOfSteps<T, 4>(frequencies);
    case 5:
      return rowOfSteps<T, 5>(frequencies);
    case 6:
      return rowOfSteps<T, 6>(frequencies);
    case 7:
      return rowOfSteps<T, 7>(frequencies);
    default:
      return rowOfSteps<T, 8>(frequencies);
  }
}

#pragma GCC diagnostic pop

void Row8(const KernelPlan& f, const std::uint8_t* const* samples, const float* rx, const float* ry,
          int width, float* depth, float* texture, float* confidence, std::size_t* counts) {
  rowFunction<std::uint8_t>(f.steps, f.frequencies)(f, samples, rx, ry, width, depth, texture,
                                                    confidence, counts);
}

void Row16(const KernelPlan& f, const std::uint16_t* const* samples, const float* rx,
           const float* ry, int width, float* depth, float* texture, float* confidence,
           std::size_t* counts) {
  rowFunction<std::uint16_t>(f.steps, f.frequencies)(f, samples, rx, ry, width, depth, texture,
                                                     confidence, counts);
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

bool kernelSupports(int steps, int frequencies) {
  return steps >= 3 && steps <= kMaxFusedSteps && frequencies >= 2 && frequencies <= 4;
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
