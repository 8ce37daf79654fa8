#include "pipeline/decode/frame_set.h"

#include <string>

#include "pipeline/core/error.h"

namespace gridscan {
namespace {

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

template <typename Pixel>
void checkSamples(const Grid<Pixel>& image, int bit_depth, const std::string& what, int k) {
  const unsigned max = (1u << bit_depth) - 1;
  const Pixel* p = image.data();
  for (std::size_t i = 0, n = image.size(); i < n; ++i)
    if (p[i] > max) {
      const int u = int(i % std::size_t(image.width())), v = int(i / std::size_t(image.width()));
      throw Error(what + ": frame " + std::to_string(k) + ": pixel (" + std::to_string(u) + ", " +
                  std::to_string(v) + ") is " + std::to_string(p[i]) + ", above the " +
                  std::to_string(bit_depth) + "-bit maximum " + std::to_string(max));
    }
}

}  // namespace

int FrameSet::width() const {
  if (frames.empty()) return 0;
  return std::visit([](const auto& image) { return image.width(); }, frames.front());
}

int FrameSet::height() const {
  if (frames.empty()) return 0;
  return std::visit([](const auto& image) { return image.height(); }, frames.front());
}

void FrameSet::validate(std::string_view what_view) const {
  const std::string what(what_view);
  if (bit_depth < 8 || bit_depth > 16)
    throw Error(what + ": bit depth " + std::to_string(bit_depth) + " is not in 8..16");
  if (int(frames.size()) != sequence.count())
    throw Error(what + ": " + std::to_string(frames.size()) + " frames, but the sequence \"" +
                sequence.text() + "\" has " + std::to_string(sequence.count()) + " patterns");
  const int w = width(), h = height();
  for (int k = 0; k < int(frames.size()); ++k) {
    const FrameImage& frame = frames[std::size_t(k)];
    const bool eight = std::holds_alternative<Image8>(frame);
    if (eight != (bit_depth == 8))
      throw Error(what + ": frame " + std::to_string(k) + " is " +
                  (eight ? "an 8-bit image" : "a 16-bit image") + " but the bit depth is " +
                  std::to_string(bit_depth) +
                  (bit_depth == 8 ? " (needs Image8)" : " (needs Image16)"));
    std::visit(
        [&](const auto& image) {
          if (image.width() != w || image.height() != h)
            throw Error(what + ": frame " + std::to_string(k) + " is " +
                        sizeText(image.width(), image.height()) + ", frame 0 is " + sizeText(w, h));
          if (image.empty()) throw Error(what + ": frame " + std::to_string(k) + " is empty");
          if (!eight && bit_depth < 16) checkSamples(image, bit_depth, what, k);
        },
        frame);
  }
}

}  // namespace gridscan
