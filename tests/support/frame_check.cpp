#include "tests/support/frame_check.h"

#include "tests/support/same_bits.h"

namespace gridscan::testing {
namespace {

FrameImage renderPattern(const sim::Imager& truth, sim::Shot shot, int pattern) {
  shot.pattern = pattern;
  return truth.render(shot);
}

}  // namespace

int patternShown(const drivers::Frame& frame, const sim::Imager& truth, sim::Shot shot,
                 int expected) {
  shot.noise_seed = frame.id;
  if (sameBits(frame.image, renderPattern(truth, shot, expected))) return expected;
  for (int k = 0; k < shot.sequence->count(); ++k)
    if (k != expected && sameBits(frame.image, renderPattern(truth, shot, k))) return k;
  return drivers::Frame::kUnknownPattern;
}

bool patternsDistinct(const sim::Imager& truth, sim::Shot shot) {
  std::vector<FrameImage> images;
  for (int k = 0; k < shot.sequence->count(); ++k) images.push_back(renderPattern(truth, shot, k));
  for (std::size_t i = 0; i < images.size(); ++i)
    for (std::size_t j = i + 1; j < images.size(); ++j)
      if (sameBits(images[i], images[j])) return false;
  return true;
}

}  // namespace gridscan::testing
