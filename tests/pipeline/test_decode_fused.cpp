// The fused one-pass decode (pipeline/decode/internal/fused_heterodyne.h) against the row passes: a
// decode without DecodeMaps takes the fused path for heterodyne vertical fringes, one with maps the
// row passes. Texture and confidence must be the same bits and the same pixels must be valid; depth
// may differ in its last bits, where GCC contracts a product and a sum into one FMA in one build
// of the unwrapping or triangulation and not in the other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "pipeline/decode/internal/fused_heterodyne.h"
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

void expectSameDepths(const Grid<float>& a, const Grid<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  std::size_t validity = 0, far = 0;
  std::int64_t worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(a[i]) || std::isnan(b[i])) {
      validity += std::isnan(a[i]) != std::isnan(b[i]);
      continue;
    }
    const std::int64_t d = ulps(a[i], b[i]);
    far += d > kMaxUlps;
    worst = std::max(worst, d);
  }
  EXPECT_EQ(validity, 0u) << "pixels valid in one decode only";
  EXPECT_EQ(far, 0u) << "depths more than " << kMaxUlps << " ulps apart; the worst " << worst;
}

// Decodes `frames` without maps (the fused kernel) and with them (the row passes) and compares;
// returns the kernel's patch.
DepthPatch expectSameDecodes(const sim::RigSpec& rig, const PatternSequence& sequence,
                             const FrameSet& frames) {
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 2});
  DepthPatch fused = decoder.decode(frames);
  DecodeMaps maps;
  const DepthPatch rows = decoder.decode(frames, &maps);
  SCOPED_TRACE(sequence.text() + ", " + std::to_string(frames.bit_depth) + "-bit, " +
               std::to_string(fused.width()) + " px wide");
  expectSameDepths(fused.depth(), rows.depth());
  expectSameBits(*fused.confidence(), *rows.confidence(), "confidence");
  expectSameBits(*fused.texture(), *rows.texture(), "texture");
  return fused;
}

void expectFusedMatchesRowPasses(const sim::RigSpec& rig, const std::string& sequence_text) {
  if (!detail::fusedHeterodyneAvailable())
    GTEST_SKIP() << "no AVX-512 here: every decode takes the row passes";
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence =
      compensatedSequence(rig, PatternSequence::parse(sequence_text).spec());
  const DepthPatch fused = expectSameDecodes(rig, sequence, sim::renderFrameSet(view, sequence, 7));
  // The comparison is of a real decode: most of the sphere and plane are measured.
  EXPECT_GT(fused.acquisitionRatio(), 0.4);
}

TEST(DecodeFused, MatchesTheRowPassesForTheDefaultSequence) {
  expectFusedMatchesRowPasses(sim::RigSpec{}, "het:steps=4;periods=20,22,24");
}

TEST(DecodeFused, MatchesTheRowPassesForOtherStepAndFrequencyCounts) {
  expectFusedMatchesRowPasses(sim::RigSpec{}, "het:steps=3;periods=32,33");
  expectFusedMatchesRowPasses(sim::RigSpec{}, "het:steps=8;periods=18,20,22,24");
  // 8-bit 4-step frames take the kernel's 16-bit integer sums at every frequency count.
  expectFusedMatchesRowPasses(sim::RigSpec{}, "het:steps=4;periods=30,31");
  expectFusedMatchesRowPasses(sim::RigSpec{}, "het:steps=4;periods=18,20,22,24");
}

TEST(DecodeFused, MatchesTheRowPassesForTwelveBitsAndARowThatIsNotWholeVectors) {
  // 1000 columns: 62 vectors of 16 and 8 pixels for the kernel's one-pixel tail.
  expectFusedMatchesRowPasses(rigOfWidth(1000, 12), "het:steps=4;periods=20,22,24");
}

TEST(DecodeFused, MatchesTheRowPassesForEightBitsAndARowThatIsNotWholeVectors) {
  // 1016 columns: 31 blocks of the 32 pixels the 8-bit 4-step sums take, one vector of 16 and 8
  // pixels for the one-pixel tail.
  expectFusedMatchesRowPasses(rigOfWidth(1016, 8), "het:steps=4;periods=20,22,24");
}

// Samples over the whole 8-bit range at the most frequencies the kernel takes, a third of them 0
// and a third 255, so that many pixels reach |S| or |C| = 255: the integer sums must be the float
// sums' to the bit there too. (Their largest possible values, A summed over 16 frames 4080 and B^2
// over four frequencies 520200, fit the 16- and 32-bit lanes and stay below 2^24.)
TEST(DecodeFused, EightBitSumsAreExactOverTheWholeSampleRange) {
  if (!detail::fusedHeterodyneAvailable())
    GTEST_SKIP() << "no AVX-512 here: every decode takes the row passes";
  const sim::RigSpec rig = rigOfWidth(1016, 8);
  const PatternSequence sequence =
      compensatedSequence(rig, PatternSequence::parse("het:steps=4;periods=18,20,22,24").spec());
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
