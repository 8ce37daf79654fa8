#include "tests/support/frame_check.h"

#include <cstring>
#include <variant>

namespace gridscan::testing {
namespace {

bool same(const FrameImage& a, const FrameImage& b) {
  if (a.index() != b.index()) return false;
  return std::visit(
      [&](const auto& x) {
        const auto& y = std::get<std::decay_t<decltype(x)>>(b);
        return x.width() == y.width() && x.height() == y.height() &&
               std::memcmp(x.data(), y.data(), x.bytes()) == 0;
      },
      a);
}

FrameImage renderPattern(const sim::Imager& truth, sim::Shot shot, int pattern) {
  shot.pattern = pattern;
  return truth.render(shot);
}

}  // namespace

int patternShown(const drivers::Frame& frame, const sim::Imager& truth, sim::Shot shot,
                 int expected) {
  shot.noise_seed = frame.id;
  if (same(frame.image, renderPattern(truth, shot, expected))) return expected;
  for (int k = 0; k < shot.sequence->count(); ++k)
    if (k != expected && same(frame.image, renderPattern(truth, shot, k))) return k;
  return drivers::Frame::kUnknownPattern;
}

bool patternsDistinct(const sim::Imager& truth, sim::Shot shot) {
  std::vector<FrameImage> images;
  for (int k = 0; k < shot.sequence->count(); ++k) images.push_back(renderPattern(truth, shot, k));
  for (std::size_t i = 0; i < images.size(); ++i)
    for (std::size_t j = i + 1; j < images.size(); ++j)
      if (same(images[i], images[j])) return false;
  return true;
}

}  // namespace gridscan::testing
