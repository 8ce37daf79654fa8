// Projector gamma: measured from flat frames, and the phase ripple it causes removed by
// pre-compensating the patterns with the measured value.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/decode/projector_gamma.h"
#include "tests/pipeline/decode_scenes.h"
#include "tests/support/error_text.h"

namespace gridscan {
namespace {

ProjectorResponse measureOn(const sim::ViewRenderer& view) {
  std::vector<double> drives;
  std::vector<FrameImage> frames;
  for (int k = 0; k <= 8; ++k) {
    drives.push_back(k / 8.0);
    frames.push_back(view.renderFlat(k / 8.0, 500 + std::uint64_t(k)));
  }
  return measureProjectorResponse(drives, frames, view.rig().camera.bit_depth);
}

// 9 levels over about a million pixels: the noise in the fit is negligible; what is left is the
// camera's rounding at the dim levels (d = 1/8 gives about 2 DN), a few thousandths of gamma.
TEST(ProjectorGamma, MeasuresTheSimulatedProjectorsGamma) {
  for (double gamma : {1.0, 1.8, 2.2, 2.6}) {
    sim::RigSpec rig;
    rig.projector.gamma = gamma;
    const sim::ViewRenderer view(rig, sim::namedScene("plane"), 0);
    const ProjectorResponse r = measureOn(view);
    std::printf("gamma %.1f: measured %.4f over %zu pixels, residual %.5f\n", gamma, r.gamma,
                r.pixels, r.rms_residual);
    EXPECT_NEAR(r.gamma, gamma, 0.02);
    EXPECT_LT(r.rms_residual, 0.005);
  }
}

// Gamma bends each sinusoid into harmonics; N steps alias harmonic k into the phase when k = +-1
// mod N. With gamma 2.2 the second harmonic dominates, so 3 steps show the ripple (4 steps alias
// only the small third and fifth harmonics).
TEST(ProjectorGamma, CompensationRemovesThePhaseRippleOfGammaTwoPointTwo) {
  const sim::RigSpec rig;  // projector gamma 2.2
  ASSERT_EQ(rig.projector.gamma, 2.2);
  const sim::ViewRenderer view(rig, sim::namedScene("plane:tilt=10,15"), 0);
  PatternSpec spec;
  spec.steps = 3;
  const testing::PhaseError raw = testing::phaseError(rig, view, PatternSequence(spec), 21);
  spec.gamma = measureOn(view).gamma;
  const testing::PhaseError compensated = testing::phaseError(rig, view, PatternSequence(spec), 21);
  std::printf(
      "phase error RMS: uncompensated %.5f rad (%.2fx floor), compensated with gamma "
      "%.3f %.5f rad (%.3fx floor)\n",
      raw.rms, raw.rms / raw.floor, spec.gamma, compensated.rms,
      compensated.rms / compensated.floor);
  EXPECT_GT(raw.rms, 2 * raw.floor);
  EXPECT_NEAR(compensated.rms / compensated.floor, 1.0, 0.1);
}

TEST(ProjectorGamma, BadMeasurementsAreClearErrors) {
  using testing::errorOf;
  const Image8 flat(64, 64, std::uint8_t(100));
  const std::vector<FrameImage> two{flat, flat};
  const std::vector<double> ends{0, 1};
  EXPECT_NE(errorOf([&] { measureProjectorResponse(ends, two, 8); }).find("between them"),
            std::string::npos);
  const std::vector<double> three{0, 0.5, 1};
  EXPECT_NE(
      errorOf([&] { measureProjectorResponse(three, two, 8); }).find("3 drive levels but 2 frames"),
      std::string::npos);
  const std::vector<FrameImage> flats{flat, flat, flat};
  EXPECT_NE(errorOf([&] { measureProjectorResponse(three, flats, 8); }).find("only 0 pixels"),
            std::string::npos);
  const std::vector<double> out{0, 1.5, 1};
  EXPECT_NE(errorOf([&] { measureProjectorResponse(out, flats, 8); }).find("not in [0, 1]"),
            std::string::npos);
}

}  // namespace
}  // namespace gridscan
