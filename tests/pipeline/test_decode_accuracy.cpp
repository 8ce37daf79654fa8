// The decoder against the simulator's truth. Tolerances come from the noise model
// (docs/simulator.md): the phase floor sigma_phi = sqrt(2/N) sigma / B, carried through unwrapping
// and triangulation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "pipeline/decode/internal/projector_triangulation.h"
#include "tests/pipeline/decode_scenes.h"

namespace gridscan {
namespace {

using testing::compensatedSequence;
using testing::phaseVariance;

// Phase RMS on a plane against sqrt(2/N) sigma / B, the pixel's floor from its measured A and B.
void expectPhaseAtTheFloor(int steps) {
  const sim::RigSpec rig;
  const sim::ViewRenderer view(rig, sim::namedScene("plane:tilt=10,15"), 0);
  PatternSpec spec;
  spec.steps = steps;
  const testing::PhaseError e = testing::phaseError(rig, view, compensatedSequence(rig, spec), 7);
  ASSERT_GT(e.pixels, 500000u);
  std::printf("N = %d: phase error RMS %.5f rad, floor %.5f rad, ratio %.3f over %zu pixels\n",
              steps, e.rms, e.floor, e.rms / e.floor, e.pixels);
  EXPECT_NEAR(e.rms / e.floor, 1.0, 0.1);
}

TEST(DecodeAccuracy, PhaseErrorOnAPlaneIsAtTheFloorForThreeSteps) {
  expectPhaseAtTheFloor(3);
}
TEST(DecodeAccuracy, PhaseErrorOnAPlaneIsAtTheFloorForFourSteps) {
  expectPhaseAtTheFloor(4);
}
TEST(DecodeAccuracy, PhaseErrorOnAPlaneIsAtTheFloorForEightSteps) {
  expectPhaseAtTheFloor(8);
}
// Beyond 8 steps the decoder takes its step-by-step path.
TEST(DecodeAccuracy, PhaseErrorOnAPlaneIsAtTheFloorForTwelveSteps) {
  expectPhaseAtTheFloor(12);
}

// An unwrapping error moves the projector coordinate by at least a beat of two periods' orders
// (4 px for 20, 22, 24); phase noise at a valid pixel is about 0.05 px. A quarter of the finest
// period separates the two.
struct PartCounts {
  std::size_t valid = 0, unwrap_errors = 0, valid_not_lit = 0, lit = 0;
};

PartCounts decodePartView(const sim::RigSpec& rig, const sim::Scene& part, int view_index) {
  const sim::ViewRenderer view(rig, part, view_index);
  const PatternSequence sequence = compensatedSequence(rig);
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 0});
  DecodeMaps maps;
  const DepthPatch patch =
      decoder.decode(sim::renderFrameSet(view, sequence, 100 + std::uint64_t(view_index)), &maps);
  const float limit = 0.25f * float(sequence.spec().periods[0]);
  PartCounts c;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      c.lit += view.truth().valid(u, v);
      if (!patch.valid(u, v)) continue;
      ++c.valid;
      if (!view.truth().valid(u, v)) {
        ++c.valid_not_lit;
        continue;
      }
      c.unwrap_errors += std::abs(maps.projector_u(u, v) - view.truth().projector_u(u, v)) > limit;
    }
  return c;
}

TEST(DecodeAccuracy, PartHasAtMostOneUnwrappingErrorPerMillionValidPixels) {
  const sim::RigSpec rig;
  const sim::Scene part = sim::namedScene("part");
  PartCounts total;
  for (int view = 0; view < 8; view += 3) {
    const PartCounts c = decodePartView(rig, part, view);
    std::printf("part view %d: %zu valid of %zu lit, %zu unwrapping errors\n", view, c.valid, c.lit,
                c.unwrap_errors);
    total.valid += c.valid;
    total.unwrap_errors += c.unwrap_errors;
    total.lit += c.lit;
  }
  std::printf(
      "part: %zu unwrapping errors in %zu valid pixels (%.3f per million), %.4f of lit "
      "pixels decoded\n",
      total.unwrap_errors, total.valid, 1e6 * double(total.unwrap_errors) / total.valid,
      double(total.valid) / double(total.lit));
  ASSERT_GT(total.valid, 1000000u);
  EXPECT_LE(double(total.unwrap_errors), 1e-6 * double(total.valid));
}

TEST(DecodeAccuracy, ShadowedAndOccludedPixelsAreNeverValid) {
  const sim::RigSpec rig;
  const sim::Scene part = sim::namedScene("part");
  for (int view : {1, 5}) {
    const PartCounts c = decodePartView(rig, part, view);
    EXPECT_GT(c.valid, 200000u) << "view " << view;
    EXPECT_EQ(c.valid_not_lit, 0u) << "view " << view;
  }
}

// Depth noise predicted per pixel: the phase floor of each frequency, combined as the decoder
// does (weights 1/P^2: sigma_u^2 = sigma_phi^2 / (4 pi^2 sum 1/P^2)), times |dz/du_p| from the
// exact triangulation.
TEST(DecodeAccuracy, SphereOnPlaneDepthErrorIsWhatThePhaseFloorPredicts) {
  const sim::RigSpec rig;
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence = compensatedSequence(rig);
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 0});
  const DepthPatch patch = decoder.decode(sim::renderFrameSet(view, sequence, 11));
  const detail::ProjectorTriangulation triangulation(rig.model());
  double inverse_p2 = 0;
  for (double p : sequence.spec().periods) inverse_p2 += 1 / (p * p);
  double error2 = 0, predicted2 = 0;
  std::size_t n = 0;
  for (int v = 0; v < patch.height(); v += 2)
    for (int u = 0; u < patch.width(); u += 2) {
      if (!patch.valid(u, v) || !view.truth().valid(u, v)) continue;
      const double truth = view.truth().depth.depth()(u, v);
      const double e = patch.depth()(u, v) - truth;
      const double up = view.truth().projector_u(u, v);
      const double slope = (triangulation.columnDepth(u, v, up + 0.05) -
                            triangulation.columnDepth(u, v, up - 0.05)) /
                           0.1;
      const double phase2 = phaseVariance(rig, sequence.spec().steps, (*patch.texture())(u, v),
                                          (*patch.confidence())(u, v));
      error2 += e * e;
      predicted2 += slope * slope * phase2 / (4 * M_PI * M_PI * inverse_p2);
      ++n;
    }
  ASSERT_GT(n, 150000u);
  const double rms = std::sqrt(error2 / double(n)), predicted = std::sqrt(predicted2 / double(n));
  std::printf(
      "sphere-on-plane: depth RMS %.2f um, predicted by the phase floor %.2f um, ratio "
      "%.3f over %zu pixels\n",
      1e3 * rms, 1e3 * predicted, rms / predicted, n);
  EXPECT_LE(rms, 1.5 * predicted);
  EXPECT_GE(rms, predicted / 1.5);
}

}  // namespace
}  // namespace gridscan
