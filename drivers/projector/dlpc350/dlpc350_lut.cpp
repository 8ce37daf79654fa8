#include "drivers/projector/dlpc350/dlpc350_lut.h"

#include "pipeline/core/error.h"

namespace gridscan::drivers::dlpc350 {

FlashSequence mapToFlash(const PatternSequence& sequence, int first_image, Leds leds,
                         const std::string& id) {
  const PatternSpec& spec = sequence.spec();
  if (spec.bits != 8)
    throw Error(id + ": the sequence is " + std::to_string(spec.bits) +
                "-bit; the DLPC350 shows 8-bit patterns at most, and this backend maps 8-bit "
                "ones (bits=8)");
  if (spec.width != kWidth || spec.height != kHeight)
    throw Error(id + ": the sequence is made for " + std::to_string(spec.width) + "x" +
                std::to_string(spec.height) + "; the DLPC350's DMD is " + std::to_string(kWidth) +
                "x" + std::to_string(kHeight) + " (size=912x1140)");
  const int count = sequence.count();
  if (count == 0) throw Error(id + ": the sequence has no patterns");
  if (count > kMaxLutEntries)
    throw Error(id + ": the sequence has " + std::to_string(count) +
                " patterns; the DLPC350's pattern LUT holds " + std::to_string(kMaxLutEntries));
  const int images = (count + kPatternsPerImage - 1) / kPatternsPerImage;
  if (first_image + images - 1 > 255)
    throw Error(id + ": the sequence needs flash images " + std::to_string(first_image) + ".." +
                std::to_string(first_image + images - 1) + "; an image index is at most 255");
  FlashSequence out;
  for (int k = 0; k < count; ++k) {
    LutEntry entry;
    entry.pattern = k % kPatternsPerImage;
    entry.bit_depth = 8;
    entry.leds = leds;
    // The next image's planes come in with a buffer swap at its first pattern.
    entry.buffer_swap = entry.pattern == 0;
    out.entries.push_back(entry);
  }
  for (int i = 0; i < images; ++i) out.images.push_back(static_cast<std::uint8_t>(first_image + i));
  return out;
}

}  // namespace gridscan::drivers::dlpc350
