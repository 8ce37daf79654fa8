// The kernel (pipeline/decode/internal/decode_kernel.h) on every SIMD target this CPU runs, forced
// by DecodeOptions::target, against the row passes: a decode without DecodeMaps takes the kernel
// for every codec (het, nt, gray) and orientation (v, vh), one with maps the row passes. The same
// pixels must be valid, and as many of each status; texture and confidence must be the same bits
// where their sums are exact (4 steps of 8 bits); elsewhere they, and depth everywhere, may differ
// in their last bits, where GCC contracts a product and a sum into one FMA in one build and not in
// the other (the row passes' AVX2 clone does, the SSE4 and scalar targets cannot). The targets this
// CPU does not run (AVX-512 on an AVX2 machine) are built, and DecodeTargets checks that they are
// there, but they cannot run here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <string>

#include "tests/pipeline/decode_scenes.h"

namespace gridscan {
namespace {

using testing::compensatedSequence;
using testing::expectSameBits;
using testing::rigOfWidth;

// Distance in units in the last place between two finite floats of the same sign.
std::int64_t ulps(float a, float b) {
  std::int32_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return std::abs(std::int64_t(ia) - std::int64_t(ib));
}

// A contraction changes one rounding; a few of them reach the depth through the heterodyne means,
// the Newton step and the depth's division. 8 ulps at 450 mm is 0.24 um, about the 2e-4 projector
// pixels the triangulation's own step count allows and a hundredth of the depth noise.
constexpr std::int64_t kMaxUlps = 8;
// Texture and confidence where the sums are not exact (steps other than 4, or more than 8 bits):
// A is F roundings of a sum of samples and B a square root of F, so a contraction moves each by
// about an ulp; but where S and C nearly cancel (B near 0) the difference is that of their own
// N roundings of products of samples, each at most an ulp of full scale.
constexpr std::int64_t kMaxSumUlps = 2;

float sumTolerance(int steps, int bit_depth) {
  const float full = float((1 << bit_depth) - 1);
  return float(steps) * (std::nextafter(full, 2 * full) - full);
}

// The same pixels valid (not NaN) in both, and the values within `max_ulps` or `max_difference`.
void expectWithinUlps(const Grid<float>& a, const Grid<float>& b, std::int64_t max_ulps,
                      const char* what, float max_difference = 0) {
  ASSERT_EQ(a.size(), b.size());
  std::size_t validity = 0, far = 0;
  std::int64_t worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) {
      validity += std::isnan(a[i]) != std::isnan(b[i]);
      continue;
    }
    const std::int64_t d = ulps(a[i], b[i]);
    far += d > max_ulps && !(std::abs(a[i] - b[i]) <= max_difference);
    worst = std::max(worst, d);
  }
  EXPECT_EQ(validity, 0u) << what << ": pixels valid in one decode only";
  EXPECT_EQ(far, 0u) << what << ": values more than " << max_ulps << " ulps and " << max_difference
                     << " apart; the worst " << worst << " ulps";
}

// The counts are those of the status map.
void expectCountsOfStatusMap(const DecodeCounts& counts, const Grid<DecodeStatus>& status) {
  DecodeCounts of_map;
  for (std::size_t i = 0; i < status.size(); ++i) ++of_map.pixels[std::size_t(status[i])];
  EXPECT_EQ(counts.pixels, of_map.pixels);
}

// Decodes `frames` without maps (the kernel, forced to each target this CPU runs) and with them
// (the row passes) and compares, the pixels per status too; returns the kernel's patch of the last
// target.
DepthPatch expectSameDecodes(const sim::RigSpec& rig, const PatternSequence& sequence,
                             const FrameSet& frames) {
  DecodeMaps maps;
  DecodeCounts row_counts;
  const DepthPatch rows = FringeDecoder(rig.model(), sequence).decode(frames, row_counts, &maps);
  expectCountsOfStatusMap(row_counts, maps.status);
  std::optional<DepthPatch> fast;
  for (const std::string& target : runnableDecodeTargets()) {
    const FringeDecoder decoder(rig.model(), sequence, {.threads = 2, .target = target});
    EXPECT_EQ(decoder.target(), target);
    DecodeCounts counts;
    fast = decoder.decode(frames, counts);
    EXPECT_EQ(counts.pixels, row_counts.pixels) << target << ": pixels per status";
    SCOPED_TRACE(target + ": " + sequence.text() + ", " + std::to_string(frames.bit_depth) +
                 "-bit, " + std::to_string(fast->width()) + " px wide");
    expectWithinUlps(fast->depth(), rows.depth(), kMaxUlps, "depth");
    // With 4 steps of 8 bits S and C are differences of samples and every sum is an integer below
    // 2^24, exact in float on every target, contracted or not.
    if (sequence.spec().steps == 4 && frames.bit_depth == 8) {
      expectSameBits(*fast->confidence(), *rows.confidence(), "confidence");
      expectSameBits(*fast->texture(), *rows.texture(), "texture");
    } else {
      const float tolerance = sumTolerance(sequence.spec().steps, frames.bit_depth);
      expectWithinUlps(*fast->confidence(), *rows.confidence(), kMaxSumUlps, "confidence",
                       tolerance);
      expectWithinUlps(*fast->texture(), *rows.texture(), kMaxSumUlps, "texture", tolerance);
    }
  }
  return std::move(*fast);
}

// Rows that end in part of a vector on every x86-64 target, and in part of the kernel's span of 128
// pixels: 1013 = 126 vectors of 8 (AVX2) and 5 pixels, 253 of 4 (SSE4) and 1, 63 of 16 (AVX-512)
// and 5; 1001 = 125 of 8 and 1, 250 of 4 and 1, 62 of 16 and 9.
constexpr int kWidth = 1013, kOtherWidth = 1001;

void expectKernelMatchesRowPasses(const sim::RigSpec& rig, const std::string& sequence_text) {
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence =
      compensatedSequence(rig, PatternSequence::parse(sequence_text).spec());
  const DepthPatch fast = expectSameDecodes(rig, sequence, sim::renderFrameSet(view, sequence, 7));
  // The comparison is of a real decode: most of the sphere and plane are measured.
  EXPECT_GT(fast.acquisitionRatio(), 0.4);
}

TEST(DecodeKernel, MatchesTheRowPassesForTheDefaultSequence) {
  expectKernelMatchesRowPasses(sim::RigSpec{}, "het:steps=4;periods=20,22,24");
}

TEST(DecodeKernel, MatchesTheRowPassesForOtherStepAndFrequencyCounts) {
  expectKernelMatchesRowPasses(sim::RigSpec{}, "het:steps=3;periods=32,33");
  expectKernelMatchesRowPasses(sim::RigSpec{}, "het:steps=8;periods=18,20,22,24");
  // 8-bit 4-step frames take the kernel's integer sums at every frequency count.
  expectKernelMatchesRowPasses(sim::RigSpec{}, "het:steps=4;periods=30,31");
  expectKernelMatchesRowPasses(sim::RigSpec{}, "het:steps=4;periods=18,20,22,24");
}

TEST(DecodeKernel, MatchesTheRowPassesForTwelveBitsAndARowThatIsNotWholeVectors) {
  expectKernelMatchesRowPasses(rigOfWidth(kOtherWidth, 12), "het:steps=4;periods=20,22,24");
}

// The simulator renders 8 and 12 bits: 16-bit frames are its 12-bit ones times 16, with the low
// bits filled, so that the sums reach the 16-bit range.
TEST(DecodeKernel, MatchesTheRowPassesForSixteenBits) {
  const sim::RigSpec rig = rigOfWidth(kOtherWidth, 12);
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence =
      compensatedSequence(rig, PatternSequence::parse("het:steps=4;periods=20,22,24").spec());
  FrameSet frames = sim::renderFrameSet(view, sequence, 7);
  frames.bit_depth = 16;
  for (FrameImage& f : frames.frames) {
    Image16& image = std::get<Image16>(f);
    for (std::size_t i = 0; i < image.size(); ++i)
      image[i] = std::uint16_t(image[i] * 16 + (i * 7) % 16);
  }
  EXPECT_GT(expectSameDecodes(rig, sequence, frames).acquisitionRatio(), 0.4);
}

TEST(DecodeKernel, MatchesTheRowPassesForEightBitsAndARowThatIsNotWholeVectors) {
  expectKernelMatchesRowPasses(rigOfWidth(kWidth, 8), "het:steps=4;periods=20,22,24");
}

TEST(DecodeKernel, MatchesTheRowPassesForNumberTheoretic) {
  expectKernelMatchesRowPasses(rigOfWidth(kWidth, 8), "nt:steps=4;periods=9,11,13");
  expectKernelMatchesRowPasses(rigOfWidth(kOtherWidth, 12), "nt:steps=5;periods=31,32");
}

TEST(DecodeKernel, MatchesTheRowPassesForGrayCode) {
  expectKernelMatchesRowPasses(rigOfWidth(kWidth, 8), "gray:steps=4;periods=16");
  expectKernelMatchesRowPasses(rigOfWidth(kOtherWidth, 12), "gray:steps=3;periods=24");
}

TEST(DecodeKernel, MatchesTheRowPassesForBothOrientations) {
  expectKernelMatchesRowPasses(rigOfWidth(kWidth, 8), "het:steps=4;periods=20,22,24;orient=vh");
  expectKernelMatchesRowPasses(rigOfWidth(kOtherWidth, 12), "nt:steps=4;periods=9,11,13;orient=vh");
  expectKernelMatchesRowPasses(rigOfWidth(kWidth, 8), "gray:steps=4;periods=16;orient=vh");
  expectKernelMatchesRowPasses(rigOfWidth(kOtherWidth, 12), "gray:steps=6;periods=20;orient=vh");
}

// Samples over the whole 8-bit range at the most frequencies the kernel takes (four on each axis),
// a third of them 0 and a third 255, so that many pixels reach |S| or |C| = 255: the integer sums
// must be the float sums' to the bit there too. (Their largest possible values, A summed over 32
// frames 8160 and B^2 over eight frequencies 1040400, fit the 32-bit lanes and stay below 2^24.)
TEST(DecodeKernel, EightBitSumsAreExactOverTheWholeSampleRange) {
  const sim::RigSpec rig = rigOfWidth(kWidth, 8);
  const PatternSequence sequence = compensatedSequence(
      rig, PatternSequence::parse("het:steps=4;periods=18,20,22,24;orient=vh").spec());
  FrameSet frames;
  frames.sequence = sequence;
  frames.bit_depth = 8;
  std::mt19937 random(11);
  const int width = rig.camera.intrinsics.width, height = rig.camera.intrinsics.height;
  for (int n = 0; n < sequence.count(); ++n) {
    Image8 frame(width, height);
    for (std::size_t i = 0; i < frame.size(); ++i) {
      const unsigned r = random() % 768;
      frame[i] = std::uint8_t(r < 256 ? 0 : r < 512 ? 255 : r - 512);
    }
    frames.frames.emplace_back(std::move(frame));
  }
  expectSameDecodes(rig, sequence, frames);
}

}  // namespace
}  // namespace gridscan
