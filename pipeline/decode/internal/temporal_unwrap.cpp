#include "pipeline/decode/internal/temporal_unwrap.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "pipeline/core/error.h"
#include "pipeline/decode/internal/phase_shift.h"
#include "pipeline/decode/internal/simd.h"

namespace gridscan::detail {
namespace {

// Pixels [u0, u0 + n) of the row.
template <int F, typename Count>
GRIDSCAN_DECODE_INLINE void heterodyne(const HeterodynePlan& p, const float* const* phases, int u0,
                                       Count n, float* __restrict out) {
  for (int u = u0; u < u0 + n; ++u) {
    float phase[F];
#pragma GCC unroll 8
    for (int i = 0; i < F; ++i) phase[i] = phases[i][u];
    out[u] = heterodynePixel<F>(p, phase);
  }
}

template <int F>
GRIDSCAN_DECODE_INLINE void heterodyneChunks(const HeterodynePlan& p, const float* const* phases,
                                             int width, const std::uint8_t* live,
                                             float* __restrict out) {
  forLiveChunksOrNaN(live, width, out, [&](int u0, auto n) GRIDSCAN_DECODE_LAMBDA {
    heterodyne<F>(p, phases, u0, n, out);
  });
}

GRIDSCAN_DECODE_LOOP void heterodyneRow(const HeterodynePlan& p, int frequencies,
                                        const float* const* phases, int width,
                                        const std::uint8_t* live, float* __restrict out) {
  withCount<2, kMaxFrequencies>(frequencies, [&](auto f) GRIDSCAN_DECODE_LAMBDA {
    heterodyneChunks<f>(p, phases, width, live, out);
  });
}

template <int F, typename Count>
GRIDSCAN_DECODE_INLINE void numberTheoretic(const NumberTheoreticPlan& p,
                                            const float* const* phases, int u0, Count n,
                                            float* __restrict out) {
  for (int u = u0; u < u0 + n; ++u) {
    float phase[F];
#pragma GCC unroll 8
    for (int i = 0; i < F; ++i) phase[i] = phases[i][u];
    out[u] = numberTheoreticPixel<F>(p, phase);
  }
}

template <int F>
GRIDSCAN_DECODE_INLINE void numberTheoreticChunks(const NumberTheoreticPlan& p,
                                                  const float* const* phases, int width,
                                                  const std::uint8_t* live, float* __restrict out) {
  forLiveChunksOrNaN(live, width, out, [&](int u0, auto n) GRIDSCAN_DECODE_LAMBDA {
    numberTheoretic<F>(p, phases, u0, n, out);
  });
}

GRIDSCAN_DECODE_LOOP void numberTheoreticRow(const NumberTheoreticPlan& p, int frequencies,
                                             const float* const* phases, int width,
                                             const std::uint8_t* live, float* __restrict out) {
  withCount<2, kMaxFrequencies>(frequencies, [&](auto f) GRIDSCAN_DECODE_LAMBDA {
    numberTheoreticChunks<f>(p, phases, width, live, out);
  });
}

// One of the G Gray bits' frame rows (as float) into the row's codes (addGrayBit).
GRIDSCAN_DECODE_LOOP void grayBitRow(const float* __restrict samples, const float* background,
                                     const float* modulation, int width, float* __restrict order,
                                     float* __restrict binary, float* __restrict unclear) {
  for (int u = 0; u < width; ++u)
    addGrayBit(samples[u], background[u], modulation[u], order[u], binary[u], unclear[u]);
}

// The row's coordinates from its phase, the complementary bit's frame row (as float) and the
// codes (grayPixel).
GRIDSCAN_DECODE_LOOP void grayCoordinateRow(float period, const float* phase,
                                            const float* __restrict samples,
                                            const float* background, const float* modulation,
                                            const float* order, const float* binary,
                                            const float* unclear, int width,
                                            float* __restrict out) {
  for (int u = 0; u < width; ++u)
    out[u] = grayPixel(period, phase[u], samples[u], background[u], modulation[u], order[u],
                       binary[u], unclear[u]);
}

// The Gray frame rows are converted to float a row at a time, as the phase pass's are, so that one
// row function of each kind serves 8- and 16-bit samples.
template <typename T>
void grayRow(const TemporalUnwrap& unwrap, float period, const float* phase, const T* const* gray,
             const float* background, const float* modulation, int width,
             std::vector<float>& scratch, float* coordinate) {
  scratch.assign(4 * std::size_t(width), 0.0f);
  float* order = scratch.data();
  float* binary = order + width;
  float* unclear = binary + width;
  float* samples = unclear + width;
  const int bits = unwrap.grayBits();
  for (int b = 0; b < bits; ++b) {
    convertRow(gray[b], width, samples);
    grayBitRow(samples, background, modulation, width, order, binary, unclear);
  }
  convertRow(gray[bits], width, samples);
  grayCoordinateRow(period, phase, samples, background, modulation, order, binary, unclear, width,
                    coordinate);
}

}  // namespace

TemporalUnwrap::TemporalUnwrap(const PatternSequence& sequence, PatternAxis axis,
                               float max_period_residual, float max_order_residual)
    : codec_(sequence.spec().codec),
      extent_(float(sequence.extent(axis))),
      max_period_residual_(max_period_residual),
      max_order_residual_(max_order_residual),
      gray_bits_(sequence.grayBits(axis)) {
  for (double p : sequence.spec().periods) periods_.push_back(float(p));
  const int n = frequencies();
  if (codec_ == PatternCodec::kHeterodyne) {
    HeterodynePlan& plan = heterodyne_;
    for (int i = 0; i < n; ++i) plan.period[0][std::size_t(i)] = periods_[std::size_t(i)];
    for (std::size_t l = 1; l < std::size_t(n); ++l)
      for (std::size_t i = 0; i + l < std::size_t(n); ++i)
        plan.period[l][i] =
            float(PatternSequence::beatPeriod(plan.period[l - 1][i], plan.period[l - 1][i + 1]));
    for (std::size_t l = 0; l < std::size_t(n); ++l) {
      double total = 0;
      for (std::size_t i = 0; i + l < std::size_t(n); ++i)
        total += 1.0 / (double(plan.period[l][i]) * plan.period[l][i]);
      for (std::size_t i = 0; i + l < std::size_t(n); ++i) {
        const double period = plan.period[l][i];
        plan.inverse_period[l][i] = float(1 / period);
        plan.weight[l][i] = float(1.0 / (period * total));
      }
      // Beat levels get half the tolerance. When the level above picks the wrong order for two
      // neighbours at once, their coordinates shift by their own periods, which differ by about
      // a fifth (220, 264): each lands about a tenth of a period from the mean, right at the base
      // tolerance, and the whole pixel would pass consistently wrong.
      plan.tolerance[l] = max_period_residual_ * (l == 0 ? 1.0f : 0.5f);
    }
    // Split the top period's unused span (beyond the axis) at its middle: a little below zero
    // (the border pixels' centres at -0.5 and blur) stays below zero.
    const double top = plan.period[std::size_t(n - 1)][0];
    plan.top_shift = float((0.5 * (extent_ - top) - 0.5) / top + 0.5);
    return;
  }
  if (codec_ != PatternCodec::kNumberTheoretic) return;
  // Step i joins period P_i to the modulus M of the periods before it (numberTheoreticPixel).
  NumberTheoreticPlan& plan = number_theoretic_;
  long modulus = long(periods_[0]);
  for (std::size_t i = 1; i < periods_.size(); ++i) {
    const long p = long(periods_[i]);
    long inverse = 1;
    while (inverse * modulus % p != 1) ++inverse;  // coprime: one of 1..p-1 (p >= 2)
    plan.modulus[i] = float(modulus);
    plan.inverse_modulus[i] = float(inverse);
    modulus *= p;
  }
  double total = 0;
  for (float p : periods_) total += 1.0 / (double(p) * p);
  for (std::size_t i = 0; i < periods_.size(); ++i) {
    const double p = periods_[i];
    plan.period[i] = float(p);
    plan.inverse_period[i] = float(1 / p);
    plan.weight[i] = float(1.0 / (p * p * total));
    // An order that rounded to the wrong integer leaves a residual of about 1 px, under a
    // tolerance of max_period_residual * P for these short periods: the order tolerance holds.
    plan.tolerance[i] =
        float(std::min(double(max_period_residual_) * p, double(max_order_residual_)));
  }
  plan.range = float(modulus);
  plan.wrap_above = 0.5f * (extent_ + float(modulus)) - 0.5f;
  plan.order_tolerance = max_order_residual_;
}

void TemporalUnwrap::unwrapRow(const float* const* phases, int width, const std::uint8_t* live,
                               float* coordinate) const {
  if (codec_ == PatternCodec::kHeterodyne)
    heterodyneRow(heterodyne_, frequencies(), phases, width, live, coordinate);
  else
    numberTheoreticRow(number_theoretic_, frequencies(), phases, width, live, coordinate);
}

void TemporalUnwrap::unwrapGrayRow(const float* phase, const std::uint8_t* const* gray,
                                   const float* background, const float* modulation, int width,
                                   std::vector<float>& code, float* coordinate) const {
  grayRow(*this, periods_[0], phase, gray, background, modulation, width, code, coordinate);
}

void TemporalUnwrap::unwrapGrayRow(const float* phase, const std::uint16_t* const* gray,
                                   const float* background, const float* modulation, int width,
                                   std::vector<float>& code, float* coordinate) const {
  grayRow(*this, periods_[0], phase, gray, background, modulation, width, code, coordinate);
}

}  // namespace gridscan::detail
