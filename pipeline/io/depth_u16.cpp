#include "pipeline/io/depth_u16.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan {
namespace {

// max_digits10 so a reported value can be told apart from the limits it violates.
std::string exact(double value) {
  std::ostringstream out;
  out.precision(std::numeric_limits<double>::max_digits10);
  out << value;
  return out.str();
}

std::string pixelOf(const Grid<float>& grid, std::size_t index) {
  const std::size_t width = std::size_t(grid.width());
  return "pixel (" + std::to_string(index % width) + ", " + std::to_string(index / width) + ")";
}

}  // namespace

std::optional<DepthRange> finiteDepthRange(const Grid<float>& depth) {
  const float* d = depth.data();
  const std::size_t n = depth.size();
  const float inf = std::numeric_limits<float>::infinity();
  // NaN fails both comparisons, so it never becomes the minimum or maximum; an infinity does,
  // which is how the loop detects it without a test per pixel. Eight independent lanes, so one
  // comparison need not wait for the previous one and the compiler can use vector min/max.
  constexpr std::size_t kLanes = 8;
  float lo_lane[kLanes], hi_lane[kLanes];
  std::fill_n(lo_lane, kLanes, inf);
  std::fill_n(hi_lane, kLanes, -inf);
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (std::size_t k = 0; k < kLanes; ++k) {
      lo_lane[k] = d[i + k] < lo_lane[k] ? d[i + k] : lo_lane[k];
      hi_lane[k] = d[i + k] > hi_lane[k] ? d[i + k] : hi_lane[k];
    }
  for (; i < n; ++i) {
    lo_lane[0] = d[i] < lo_lane[0] ? d[i] : lo_lane[0];
    hi_lane[0] = d[i] > hi_lane[0] ? d[i] : hi_lane[0];
  }
  const float lo = *std::min_element(lo_lane, lo_lane + kLanes);
  const float hi = *std::max_element(hi_lane, hi_lane + kLanes);
  if (lo == -inf || hi == inf) {
    i = 0;
    while (!std::isinf(d[i])) ++i;
    throw Error("depth grid: " + pixelOf(depth, i) + " holds " + (d[i] > 0 ? "+inf" : "-inf") +
                "; a depth is a finite number or NaN");
  }
  if (lo > hi) return std::nullopt;
  return DepthRange{lo, hi};
}

namespace {

void checkScale(double scale, double offset) {
  if (!(std::isfinite(scale) && scale > 0))
    throw Error("encodeDepthU16: scale must be a positive finite number, got " + exact(scale));
  if (!std::isfinite(offset) || !std::isfinite(offset + 65535.0 * scale))
    throw Error("encodeDepthU16: offset " + exact(offset) + " with scale " + exact(scale) +
                " does not give a finite depth range");
}

// t + 0.5, truncated by the caller, is round-to-nearest for t >= 0. The same expression serves the
// range check and the encoding loop, so they agree exactly; it is monotone in d.
double codeOf(float d, double offset, double inv_scale) {
  return (double(d) - offset) * inv_scale + 0.5;
}

bool representable(double t) {
  return (t >= 1.0) & (t < 65536.0);
}

// Encodes with the range already checked: every non-NaN depth lies in [range.min, range.max],
// both representable. No range test per pixel, so the loop vectorizes.
DepthU16 encodeChecked(const Grid<float>& depth, double scale, double offset) {
  DepthU16 out{Grid<std::uint16_t>(depth.width(), depth.height()), scale, offset};
  const float* d = depth.data();
  std::uint16_t* code = out.code.data();
  const double inv_scale = 1.0 / scale;
  // A NaN depth gives a NaN t, which fails the test and becomes code 0.
  for (std::size_t i = 0, n = depth.size(); i < n; ++i) {
    const double t = codeOf(d[i], offset, inv_scale);
    code[i] = std::uint16_t(std::int32_t(representable(t) ? t : 0.0));
  }
  return out;
}

DepthU16 encodeInRange(const Grid<float>& depth, const std::optional<DepthRange>& range,
                       double scale, double offset) {
  const double inv_scale = 1.0 / scale;
  if (range && !(representable(codeOf(range->min, offset, inv_scale)) &&
                 representable(codeOf(range->max, offset, inv_scale)))) {
    const float* d = depth.data();
    std::size_t i = 0;
    while (std::isnan(d[i]) || representable(codeOf(d[i], offset, inv_scale))) ++i;
    throw Error("encodeDepthU16: depth " + exact(d[i]) + " at " + pixelOf(depth, i) +
                " is outside the range [" + exact(offset + 0.5 * scale) + ", " +
                exact(offset + 65535.5 * scale) + ") that scale " + exact(scale) + " and offset " +
                exact(offset) + " represent");
  }
  return encodeChecked(depth, scale, offset);
}

}  // namespace

DepthU16 encodeDepthU16(const Grid<float>& depth) {
  const std::optional<DepthRange> range = finiteDepthRange(depth);
  if (!range) return encodeChecked(depth, 1.0, 0.0);
  const double lo = range->min, hi = range->max;
  const double scale = lo < hi ? (hi - lo) / 65534.0 : std::max(std::abs(lo), 1.0) * 0x1p-24;
  return encodeInRange(depth, range, scale, lo - scale);
}

DepthU16 encodeDepthU16(const Grid<float>& depth, double scale, double offset) {
  checkScale(scale, offset);
  return encodeInRange(depth, finiteDepthRange(depth), scale, offset);
}

Grid<float> decodeDepthU16(const DepthU16& encoded) {
  Grid<float> depth(encoded.code.width(), encoded.code.height());
  const std::uint16_t* code = encoded.code.data();
  float* d = depth.data();
  const double scale = encoded.scale, offset = encoded.offset;
  const std::uint32_t nan = std::bit_cast<std::uint32_t>(std::numeric_limits<float>::quiet_NaN());
  // NaN for code 0 through a bit mask rather than `code ? value : nan`: the compiler may not
  // evaluate floating-point arithmetic speculatively, so the select would stay a branch and the
  // loop would not vectorize.
  for (std::size_t i = 0, n = depth.size(); i < n; ++i) {
    const std::uint32_t value = std::bit_cast<std::uint32_t>(float(offset + code[i] * scale));
    const std::uint32_t none = 0u - std::uint32_t(code[i] == 0);
    d[i] = std::bit_cast<float>((value & ~none) | (nan & none));
  }
  return depth;
}

}  // namespace gridscan
