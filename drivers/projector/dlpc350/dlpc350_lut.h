// How a PatternSequence maps onto the DLPC350's flash: the flash holds pre-programmed 24-bit
// images, each three 8-bit patterns (bit-plane groups 0, 1, 2). Pattern k of the sequence is group
// k % 3 of flash image first_image + k / 3, so the images must have been written in that order
// (TI's LightCrafter 4500 GUI does). The sequence must be 8-bit (the device shows at most 8 bit
// planes a pattern) and 912x1140 (its DMD). docs/drivers.md, "The DLPC350 backend".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/projector/dlpc350/dlpc350_commands.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::drivers::dlpc350 {

constexpr int kPatternsPerImage = 3;
constexpr int kWidth = 912;
constexpr int kHeight = 1140;

struct FlashSequence {
  std::vector<LutEntry> entries;     // one a pattern, internally triggered
  std::vector<std::uint8_t> images;  // the image-index LUT: the flash images, in order
};

// Throws gridscan::Error starting with `id` when the sequence is not 8-bit or not 912x1140, has
// more patterns than the LUT holds, or needs an image index past 255.
FlashSequence mapToFlash(const PatternSequence& sequence, int first_image, Leds leds,
                         const std::string& id);

}  // namespace gridscan::drivers::dlpc350
