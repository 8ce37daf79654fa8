// The DLPC350 commands' payloads against TI's examples: the pattern configuration and exposure of
// TI's DLPC350 configuration demo (main.c, Demo_PatternSequenceLegacy: SetPatternConfig(6, true,
// 6, 2), SetExposure_FramePeriod(500000, 500000)), and the LUT words of the DLPC350 firmware's
// default sequence (DEFAULT.SEQPATLUT 0x00061800 0x00022804 0x00024808, quoted by TI on its E2E
// forum); then the exposure rule, the validation status and the sequence's mapping onto flash.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <vector>

#include "drivers/projector/dlpc350/dlpc350_commands.h"
#include "drivers/projector/dlpc350/dlpc350_lut.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers::dlpc350 {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;
using gridscan::testing::errorOf;

TEST(Dlpc350Commands, ThePatternConfigurationOfTisDemo) {
  // Counts go minus one: 6 entries, repeat, 6 patterns for trigger out 2, 2 images.
  EXPECT_EQ(patternConfigPayload(6, true, 6, 2), (Bytes{0x05, 0x01, 0x05, 0x01}));
  EXPECT_EQ(patternConfigPayload(128, false, 256, 64), (Bytes{0x7F, 0x00, 0xFF, 0x3F}));
  EXPECT_EQ(errorOf([] { patternConfigPayload(129, false, 1, 1); }),
            "LUT entries 129 is outside 1..128");
  EXPECT_EQ(errorOf([] { patternConfigPayload(1, false, 1, 65); }),
            "image LUT entries 65 is outside 1..64");
}

TEST(Dlpc350Commands, TheExposureAndPeriodOfTisDemo) {
  // 500000 us = 0x0007A120, exposure first, each least significant byte first.
  EXPECT_EQ(exposurePeriodPayload(500000us, 500000us),
            (Bytes{0x20, 0xA1, 0x07, 0x00, 0x20, 0xA1, 0x07, 0x00}));
  EXPECT_EQ(exposurePeriodPayload(9770us, 10000us),
            (Bytes{0x2A, 0x26, 0x00, 0x00, 0x10, 0x27, 0x00, 0x00}));
}

TEST(Dlpc350Commands, TheLutWordsOfTheFirmwaresDefaultSequence) {
  // 8-bit red, green and blue, patterns 0, 1, 2, internally triggered, black after each, and a
  // buffer swap before the first.
  LutEntry red{EntryTrigger::kInternal, 0, 8, Leds::kRed, false, true, true, false};
  LutEntry green{EntryTrigger::kInternal, 1, 8, Leds::kGreen, false, true, false, false};
  LutEntry blue{EntryTrigger::kInternal, 2, 8, Leds::kBlue, false, true, false, false};
  EXPECT_EQ(lutWord(red), 0x00061800u);
  EXPECT_EQ(lutWord(green), 0x00022804u);
  EXPECT_EQ(lutWord(blue), 0x00024808u);
  EXPECT_EQ(patternLutData({red, green}), (Bytes{0x00, 0x18, 0x06, 0x04, 0x28, 0x02}));
}

TEST(Dlpc350Commands, EveryLutFieldHasItsBits) {
  LutEntry entry{EntryTrigger::kNone, 24, 1, Leds::kWhite, true, false, false, true};
  EXPECT_EQ(lutWord(entry), 0x3u | 24u << 2 | 1u << 8 | 7u << 12 | 1u << 16 | 1u << 19);
  entry.pattern = 25;
  EXPECT_EQ(errorOf([&] { lutWord(entry); }), "LUT pattern number 25 is outside 0..24");
  entry.pattern = 0;
  entry.bit_depth = 9;
  EXPECT_EQ(errorOf([&] { lutWord(entry); }), "LUT bit depth 9 is outside 1..8");
}

TEST(Dlpc350Commands, TwoImagesGoInReverseOrderAsTisApiSendsThem) {
  EXPECT_EQ(imageLutData({4}), (Bytes{4}));
  EXPECT_EQ(imageLutData({4, 5}), (Bytes{5, 4}));
  EXPECT_EQ(imageLutData({4, 5, 6}), (Bytes{4, 5, 6}));
}

TEST(Dlpc350Commands, TheExposureIsThePeriodOrShorterBy230us) {
  EXPECT_FALSE(timingProblem(10000us, 10000us));
  EXPECT_FALSE(timingProblem(9770us, 10000us));
  EXPECT_EQ(timingProblem(9771us, 10000us),
            "exposure 9771 us is shorter than the period 10000 us by 229 us; the DLPC350 takes an "
            "exposure equal to the period or shorter by at least 230 us");
  EXPECT_EQ(timingProblem(10001us, 10000us),
            "exposure 10001 us is longer than the period 10000 us");
  EXPECT_EQ(timingProblem(0us, 10000us), "exposure 0 us and period 10000 us must both be positive");
  EXPECT_EQ(timingProblem(1us, 5000000000us),
            "period 5000000000 us does not fit the device's 32-bit microseconds");
  EXPECT_EQ(errorOf([] { exposurePeriodPayload(9900us, 10000us); }),
            *timingProblem(9900us, 10000us));
}

TEST(Dlpc350Commands, TriggerOut1AndTheValidationStatus) {
  EXPECT_EQ(triggerOut1Payload(false, kNoDelay, kNoDelay), (Bytes{0x00, 0xBB, 0xBB}));
  EXPECT_EQ(triggerOut1Payload(true, 0x00, 0xD5), (Bytes{0x01, 0x00, 0xD5}));
  EXPECT_EQ(validationProblems(0x00), "");
  EXPECT_EQ(validationProblems(0x03),
            "the exposure or frame period settings are invalid; the pattern numbers in the LUT "
            "are invalid");
  EXPECT_EQ(validationProblems(0x10), "the frame period and exposure differ by less than 230 us");
}

TEST(Dlpc350Lut, PatternsAreTheBitPlaneGroupsOfConsecutiveImages) {
  const PatternSequence sequence;  // 12 patterns, 8-bit, 912x1140
  ASSERT_EQ(sequence.count(), 12);
  const FlashSequence flash = mapToFlash(sequence, 5, Leds::kGreen, "dlpc350:");
  ASSERT_EQ(flash.entries.size(), 12u);
  for (int k = 0; k < 12; ++k) {
    EXPECT_EQ(flash.entries[k].pattern, k % 3) << k;
    EXPECT_EQ(flash.entries[k].bit_depth, 8);
    EXPECT_EQ(flash.entries[k].leds, Leds::kGreen);
    EXPECT_EQ(flash.entries[k].trigger, EntryTrigger::kInternal);
    EXPECT_EQ(flash.entries[k].buffer_swap, k % 3 == 0) << k;
    EXPECT_FALSE(flash.entries[k].insert_black);
  }
  EXPECT_EQ(flash.images, (Bytes{5, 6, 7, 8}));
}

TEST(Dlpc350Lut, ASequenceTheDeviceCannotHoldIsNamed) {
  PatternSpec spec;
  spec.steps = 64;  // 3 periods of 64 steps: 192 patterns
  EXPECT_EQ(errorOf([&] { mapToFlash(PatternSequence(spec), 0, Leds::kWhite, "dlpc350:"); }),
            "dlpc350:: the sequence has 192 patterns; the DLPC350's pattern LUT holds 128");
  spec = PatternSpec();
  spec.bits = 10;
  EXPECT_EQ(errorOf([&] { mapToFlash(PatternSequence(spec), 0, Leds::kWhite, "dlpc350:"); }),
            "dlpc350:: the sequence is 10-bit; the DLPC350 shows 8-bit patterns at most, and this "
            "backend maps 8-bit ones (bits=8)");
  spec = PatternSpec();
  spec.width = 1280;
  spec.height = 800;
  EXPECT_EQ(errorOf([&] { mapToFlash(PatternSequence(spec), 0, Leds::kWhite, "dlpc350:"); }),
            "dlpc350:: the sequence is made for 1280x800; the DLPC350's DMD is 912x1140 "
            "(size=912x1140)");
  EXPECT_EQ(errorOf([&] { mapToFlash(PatternSequence(), 253, Leds::kWhite, "dlpc350:"); }),
            "dlpc350:: the sequence needs flash images 253..256; an image index is at most 255");
}

}  // namespace
}  // namespace gridscan::drivers::dlpc350
