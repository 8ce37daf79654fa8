#include "drivers/projector/dlpc350/dlpc350_commands.h"

#include <limits>

#include "pipeline/core/error.h"

namespace gridscan::drivers::dlpc350 {
namespace {

void checkRange(int value, int low, int high, const char* what) {
  if (value < low || value > high)
    throw Error(std::string(what) + " " + std::to_string(value) + " is outside " +
                std::to_string(low) + ".." + std::to_string(high));
}

std::uint8_t countByte(int count) {
  return static_cast<std::uint8_t>(count - 1);
}

void appendLe32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int shift = 0; shift < 32; shift += 8)
    out.push_back(static_cast<std::uint8_t>(value >> shift));
}

}  // namespace

std::uint32_t lutWord(const LutEntry& entry) {
  checkRange(entry.pattern, 0, 24, "LUT pattern number");
  checkRange(entry.bit_depth, 1, 8, "LUT bit depth");
  std::uint32_t word = static_cast<std::uint32_t>(entry.trigger) & 0x3;
  word |= static_cast<std::uint32_t>(entry.pattern) << 2;
  word |= static_cast<std::uint32_t>(entry.bit_depth) << 8;
  word |= (static_cast<std::uint32_t>(entry.leds) & 0x7) << 12;
  if (entry.invert) word |= 1u << 16;
  if (entry.insert_black) word |= 1u << 17;
  if (entry.buffer_swap) word |= 1u << 18;
  if (entry.trigger_out_previous) word |= 1u << 19;
  return word;
}

std::vector<std::uint8_t> patternLutData(const std::vector<LutEntry>& entries) {
  std::vector<std::uint8_t> out;
  for (const LutEntry& entry : entries) {
    const std::uint32_t word = lutWord(entry);
    for (int shift = 0; shift < 24; shift += 8)
      out.push_back(static_cast<std::uint8_t>(word >> shift));
  }
  return out;
}

std::vector<std::uint8_t> imageLutData(const std::vector<std::uint8_t>& images) {
  if (images.size() == 2) return {images[1], images[0]};
  return images;
}

std::vector<std::uint8_t> patternConfigPayload(int lut_entries, bool repeat,
                                               int trigger_out2_patterns, int images) {
  checkRange(lut_entries, 1, kMaxLutEntries, "LUT entries");
  checkRange(trigger_out2_patterns, 1, kMaxTriggerOut2Patterns, "patterns for trigger out 2");
  checkRange(images, 1, kMaxImageEntries, "image LUT entries");
  return {countByte(lut_entries), static_cast<std::uint8_t>(repeat ? 1 : 0),
          countByte(trigger_out2_patterns), countByte(images)};
}

std::optional<std::string> timingProblem(std::chrono::microseconds exposure,
                                         std::chrono::microseconds period) {
  const auto us = [](std::chrono::microseconds d) { return std::to_string(d.count()) + " us"; };
  if (exposure.count() <= 0 || period.count() <= 0)
    return "exposure " + us(exposure) + " and period " + us(period) + " must both be positive";
  if (period.count() > std::numeric_limits<std::uint32_t>::max())
    return "period " + us(period) + " does not fit the device's 32-bit microseconds";
  if (exposure > period)
    return "exposure " + us(exposure) + " is longer than the period " + us(period);
  if (exposure != period && period - exposure < kMinDarkTime)
    return "exposure " + us(exposure) + " is shorter than the period " + us(period) + " by " +
           us(period - exposure) + "; the DLPC350 takes an exposure equal to the period or " +
           "shorter by at least " + us(kMinDarkTime);
  return std::nullopt;
}

std::vector<std::uint8_t> exposurePeriodPayload(std::chrono::microseconds exposure,
                                                std::chrono::microseconds period) {
  if (const auto problem = timingProblem(exposure, period)) throw Error(*problem);
  std::vector<std::uint8_t> out;
  appendLe32(out, static_cast<std::uint32_t>(exposure.count()));
  appendLe32(out, static_cast<std::uint32_t>(period.count()));
  return out;
}

std::vector<std::uint8_t> triggerOut1Payload(bool active_low, std::uint8_t rising,
                                             std::uint8_t falling) {
  return {static_cast<std::uint8_t>(active_low ? 1 : 0), rising, falling};
}

std::string validationProblems(std::uint8_t status) {
  static const char* const kBits[] = {
      "the exposure or frame period settings are invalid",
      "the pattern numbers in the LUT are invalid",
      "trigger out 1 is requested continuously or black sectors overlap",
      "a post vector was not inserted before an externally triggered vector",
      "the frame period and exposure differ by less than 230 us",
  };
  std::string out;
  for (int bit = 0; bit < 5; ++bit) {
    if ((status & (1 << bit)) == 0) continue;
    if (!out.empty()) out += "; ";
    out += kBits[bit];
  }
  return out;
}

}  // namespace gridscan::drivers::dlpc350
