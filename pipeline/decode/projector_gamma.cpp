#include "pipeline/decode/projector_gamma.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan {
namespace {

constexpr std::size_t kMinPixels = 1000;
constexpr double kMinSpan = 0.1;  // of full scale, between drive 0 and drive 1

template <typename Pixel>
const Grid<Pixel>& as(const FrameImage& f, std::size_t k) {
  if (!std::holds_alternative<Grid<Pixel>>(f))
    throw Error("projector response: frame " + std::to_string(k) +
                " does not match the bit depth of the others");
  return std::get<Grid<Pixel>>(f);
}

template <typename Pixel>
ProjectorResponse measure(std::span<const double> drives, std::span<const FrameImage> frames,
                          int bit_depth) {
  std::vector<std::size_t> order(drives.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return drives[a] < drives[b]; });
  const Grid<Pixel>& dark = as<Pixel>(frames[order.front()], order.front());
  const Grid<Pixel>& white = as<Pixel>(frames[order.back()], order.back());
  std::vector<const Grid<Pixel>*> images;
  for (std::size_t k : order) {
    images.push_back(&as<Pixel>(frames[k], k));
    if (images.back()->width() != dark.width() || images.back()->height() != dark.height())
      throw Error("projector response: frame " + std::to_string(k) + " is " +
                  std::to_string(images.back()->width()) + "x" +
                  std::to_string(images.back()->height()) + ", the others " +
                  std::to_string(dark.width()) + "x" + std::to_string(dark.height()));
  }
  const double full = double((1 << bit_depth) - 1);
  std::vector<double> sum(order.size(), 0.0);
  ProjectorResponse r;
  for (std::size_t i = 0; i < dark.size(); ++i) {
    const double lo = dark[i], hi = white[i];
    if (hi - lo < kMinSpan * full || hi >= full) continue;
    for (std::size_t k = 0; k < order.size(); ++k) sum[k] += ((*images[k])[i] - lo) / (hi - lo);
    ++r.pixels;
  }
  if (r.pixels < kMinPixels)
    throw Error("projector response: only " + std::to_string(r.pixels) +
                " pixels are lit, unsaturated and span 10% of full scale between drive 0 and 1 "
                "(need " +
                std::to_string(kMinPixels) + "); adjust the exposure");
  // gamma from the levels strictly between 0 and 1: log r = gamma log d, least squares through
  // the origin.
  double num = 0, den = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double d = drives[order[k]], response = sum[k] / double(r.pixels);
    r.drive.push_back(d);
    r.response.push_back(response);
    if (d <= 0 || d >= 1 || response <= 0) continue;
    num += std::log(response) * std::log(d);
    den += std::log(d) * std::log(d);
  }
  if (den == 0)
    throw Error("projector response: no drive level strictly between 0 and 1 has a response");
  r.gamma = num / den;
  double e2 = 0;
  for (std::size_t k = 0; k < r.drive.size(); ++k) {
    const double e = r.response[k] - std::pow(r.drive[k], r.gamma);
    e2 += e * e;
  }
  r.rms_residual = std::sqrt(e2 / double(r.drive.size()));
  return r;
}

}  // namespace

ProjectorResponse measureProjectorResponse(std::span<const double> drives,
                                           std::span<const FrameImage> frames, int bit_depth) {
  if (drives.size() != frames.size())
    throw Error("projector response: " + std::to_string(drives.size()) + " drive levels but " +
                std::to_string(frames.size()) + " frames");
  if (bit_depth < 8 || bit_depth > 16)
    throw Error("projector response: bit depth " + std::to_string(bit_depth) + " is not in 8..16");
  bool zero = false, one = false, between = false;
  for (double d : drives) {
    if (!(d >= 0 && d <= 1))
      throw Error("projector response: drive level " + std::to_string(d) + " is not in [0, 1]");
    zero |= d == 0;
    one |= d == 1;
    between |= d > 0 && d < 1;
  }
  if (!zero || !one || !between)
    throw Error(
        "projector response: the drive levels must include 0, 1 and at least one level "
        "between them");
  return bit_depth == 8 ? measure<std::uint8_t>(drives, frames, bit_depth)
                        : measure<std::uint16_t>(drives, frames, bit_depth);
}

}  // namespace gridscan
