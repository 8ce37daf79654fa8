#include "pipeline/decode/frame_set.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <type_traits>

#include "pipeline/core/error.h"
#include "pipeline/decode/internal/simd.h"

namespace gridscan {
namespace {

std::string sizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// A row's largest sample: a max reduction, which GCC vectorises (a loop that stops at the first
// bad sample does not), in clones for AVX2 and AVX-512 (SSE2 has no unsigned 16-bit max).
GRIDSCAN_DECODE_LOOP std::uint16_t largestSample(const std::uint16_t* row, int width) {
  std::uint16_t peak = 0;
  for (int u = 0; u < width; ++u) peak = std::max(peak, row[u]);
  return peak;
}

// Each row's largest sample first, and only in a row with a bad one the search for it.
void checkSamples(const Image16& image, int bit_depth, const std::string& what, int k) {
  const unsigned max = (1u << bit_depth) - 1;
  for (int v = 0; v < image.height(); ++v) {
    const std::uint16_t* row = image.row(v);
    if (largestSample(row, image.width()) <= max) continue;
    const int u =
        int(std::find_if(row, row + image.width(), [&](std::uint16_t x) { return x > max; }) - row);
    throw Error(what + ": frame " + std::to_string(k) + ": pixel (" + std::to_string(u) + ", " +
                std::to_string(v) + ") is " + std::to_string(row[u]) + ", above the " +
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
          if constexpr (std::is_same_v<std::decay_t<decltype(image)>, Image16>)
            if (bit_depth < 16) checkSamples(image, bit_depth, what, k);
        },
        frame);
  }
}

}  // namespace gridscan
