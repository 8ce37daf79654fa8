// The fused one-pass decode (pipeline/decode/fused_heterodyne.h) against the row passes: a decode
// without DecodeMaps takes the fused path for heterodyne vertical fringes, one with maps the row
// passes. Texture and confidence must be the same bits and the same pixels must be valid; depth
// may differ in its last bits, where GCC contracts a product and a sum into one FMA in one build
// of the unwrapping or triangulation and not in the other.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "pipeline/decode/fused_heterodyne.h"
#include "tests/pipeline/decode_scenes.h"

namespace gridscan {
namespace {

using testing::compensatedSequence;
using testing::expectSameBits;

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

void expectFusedMatchesRowPasses(const sim::Rig& rig, const std::string& sequence_text) {
  if (!detail::fusedHeterodyneAvailable())
    GTEST_SKIP() << "no AVX-512 here: every decode takes the row passes";
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence =
      compensatedSequence(rig, PatternSequence::parse(sequence_text).spec());
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 2});
  const FrameSet frames = sim::renderFrameSet(view, sequence, 7);
  const DepthPatch fused = decoder.decode(frames);
  DecodeMaps maps;
  const DepthPatch rows = decoder.decode(frames, &maps);
  SCOPED_TRACE(sequence_text + ", " + std::to_string(rig.camera.bit_depth) + "-bit, " +
               std::to_string(fused.width()) + " px wide");
  expectSameDepths(fused.depth(), rows.depth());
  expectSameBits(*fused.confidence(), *rows.confidence(), "confidence");
  expectSameBits(*fused.texture(), *rows.texture(), "texture");
  // The comparison is of a real decode: most of the sphere and plane are measured.
  EXPECT_GT(fused.acquisitionRatio(), 0.4);
}

TEST(DecodeFused, MatchesTheRowPassesForTheDefaultSequence) {
  expectFusedMatchesRowPasses(sim::Rig{}, "het:steps=4;periods=20,22,24");
}

TEST(DecodeFused, MatchesTheRowPassesForOtherStepAndFrequencyCounts) {
  expectFusedMatchesRowPasses(sim::Rig{}, "het:steps=3;periods=32,33");
  expectFusedMatchesRowPasses(sim::Rig{}, "het:steps=8;periods=18,20,22,24");
}

TEST(DecodeFused, MatchesTheRowPassesForTwelveBitsAndARowThatIsNotWholeVectors) {
  sim::Rig rig;
  rig.camera.bit_depth = 12;
  // 1000 columns: 62 vectors of 16 and 8 pixels for the kernel's one-pixel tail.
  rig.camera.intrinsics.width = 1000;
  rig.camera.intrinsics.cx -= 140;
  expectFusedMatchesRowPasses(rig, "het:steps=4;periods=20,22,24");
}

}  // namespace
}  // namespace gridscan
