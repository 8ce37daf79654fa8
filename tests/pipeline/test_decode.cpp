// The decoder's codecs, triangulation, masks and errors on the simulator's scenes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/decode/internal/projector_triangulation.h"
#include "tests/pipeline/decode_scenes.h"
#include "tests/support/error_text.h"

namespace gridscan {
namespace {

using testing::compensatedSequence;
using testing::errorOf;
using testing::rigOfWidth;

struct CodecResult {
  std::size_t decoded = 0;
  double decoded_fraction = 0;  // of the truth's valid pixels
  std::size_t wrong = 0;        // valid pixels off by more than a quarter period in u_p or v_p
  double depth_rms_mm = 0;
};

CodecResult decodeSphere(const std::string& sequence_text) {
  const sim::RigSpec rig;
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  PatternSpec spec = PatternSequence::parse(sequence_text).spec();
  const PatternSequence sequence = compensatedSequence(rig, spec);
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 0});
  DecodeMaps maps;
  const DepthPatch patch = decoder.decode(sim::renderFrameSet(view, sequence, 3), &maps);
  const float limit = 0.25f * float(*std::min_element(spec.periods.begin(), spec.periods.end()));
  CodecResult r;
  std::size_t truth = 0, decoded = 0;
  double e2 = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      if (!view.truth().valid(u, v)) continue;
      ++truth;
      if (!patch.valid(u, v)) continue;
      ++decoded;
      bool wrong = std::abs(maps.projector_u(u, v) - view.truth().projector_u(u, v)) > limit;
      if (!maps.projector_v.empty())
        wrong |= std::abs(maps.projector_v(u, v) - view.truth().projector_v(u, v)) > limit;
      r.wrong += wrong;
      const double e = patch.depth()(u, v) - view.truth().depth.depth()(u, v);
      e2 += e * e;
    }
  r.decoded = decoded;
  r.decoded_fraction = double(decoded) / double(truth);
  r.depth_rms_mm = std::sqrt(e2 / double(decoded));
  std::printf("%s: %.4f of lit pixels decoded, %zu wrong, depth RMS %.1f um\n",
              sequence_text.c_str(), r.decoded_fraction, r.wrong, 1e3 * r.depth_rms_mm);
  return r;
}

// The depth noise of these sequences is 15-40 um (the phase floor through the geometry, see
// test_decode_accuracy); 0.1 mm catches a bias or a wrong triangulation without being a noise test.
// Unwrapping errors (off by a quarter period or more) must stay at or under one per million.
void expectDecodesTheSphere(const std::string& sequence_text, double min_decoded_fraction) {
  const CodecResult r = decodeSphere(sequence_text);
  EXPECT_GT(r.decoded_fraction, min_decoded_fraction);
  EXPECT_LE(double(r.wrong), 1e-6 * double(r.decoded));
  EXPECT_LT(r.depth_rms_mm, 0.1);
}

TEST(Decode, HeterodyneDecodesTheSphereOnPlane) {
  expectDecodesTheSphere("het:steps=4;periods=20,22,24", 0.97);
}

TEST(Decode, NumberTheoreticDecodesTheSphereOnPlane) {
  expectDecodesTheSphere("nt:steps=4;periods=9,11,13", 0.95);
}

TEST(Decode, GrayCodeWithPhaseDecodesTheSphereOnPlane) {
  expectDecodesTheSphere("gray:steps=4;periods=16", 0.95);
}

TEST(Decode, BothOrientationsTriangulateRayToRay) {
  expectDecodesTheSphere("het:steps=4;periods=20,22,24;orient=vh", 0.95);
}

// The white pattern is a frame of the set that the decoder skips: the same fringes with and
// without it give the same patch, bit for bit, and the white frame is the brightest.
TEST(Decode, TheWhiteFrameIsSkipped) {
  const sim::RigSpec rig = rigOfWidth(320, 8);
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  PatternSpec spec;
  spec.orientation = FringeOrientation::kBoth;
  spec.white = true;
  const PatternSequence sequence = compensatedSequence(rig, spec);
  const FrameSet with = sim::renderFrameSet(view, sequence, 3);
  FrameSet without = with;
  without.sequence = sequence.withoutWhite();
  without.frames.pop_back();
  const DepthPatch a = FringeDecoder(rig.model(), sequence, {.threads = 1}).decode(with);
  const DepthPatch b = FringeDecoder(rig.model(), without.sequence, {.threads = 1}).decode(without);
  ASSERT_GT(a.validCount(), 10000u);
  EXPECT_EQ(a.validCount(), b.validCount());
  std::size_t differ = 0, brightest = 0, lit = 0;
  const auto& white = std::get<Image8>(with.frames.back());
  for (int v = 0; v < a.height(); ++v)
    for (int u = 0; u < a.width(); ++u) {
      const float da = a.depth()(u, v), db = b.depth()(u, v);
      differ += !(da == db || (std::isnan(da) && std::isnan(db)));
      if (!a.valid(u, v)) continue;
      ++lit;
      bool top = true;
      for (std::size_t k = 0; k + 1 < with.frames.size(); ++k)
        top &= std::get<Image8>(with.frames[k])(u, v) <= white(u, v) + 8;
      brightest += top;
    }
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(double(brightest), 0.99 * double(lit));
}

// Exactness under distortion: the truth's projector coordinates (exact, from the renderer's
// projector lens model) go through the float row solvers; the depth must come back to float
// precision (400 mm * 2^-24 is 0.02 um; a few ulps of the intermediate terms give 0.1-0.3 um).
void expectExactTriangulation(const sim::RigSpec& rig) {
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const detail::ProjectorTriangulation triangulation(rig.model());
  const sim::ViewTruth& truth = view.truth();
  std::vector<float> column(std::size_t(truth.depth.width())), pixel(column.size());
  double worst_column = 0, worst_pixel = 0;
  std::size_t n = 0;
  for (int v = 0; v < truth.depth.height(); ++v) {
    triangulation.columnRow(v, truth.projector_u.row(v), nullptr, column.data());
    triangulation.pixelRow(v, truth.projector_u.row(v), truth.projector_v.row(v), nullptr,
                           pixel.data());
    for (int u = 0; u < truth.depth.width(); ++u) {
      if (!truth.valid(u, v)) continue;
      const double z = truth.depth.depth()(u, v);
      worst_column = std::max(worst_column, std::abs(column[std::size_t(u)] - z));
      worst_pixel = std::max(worst_pixel, std::abs(pixel[std::size_t(u)] - z));
      ++n;
    }
  }
  std::printf(
      "projector k1 %.2f: %d/%d Newton steps, worst depth error %.3f um (column), %.3f "
      "um (pixel) over %zu pixels\n",
      rig.projector.intrinsics.distortion.k1, triangulation.columnSteps(),
      triangulation.pixelSteps(), 1e3 * worst_column, 1e3 * worst_pixel, n);
  ASSERT_GT(n, 500000u);
  EXPECT_LT(worst_column, 1e-3);
  EXPECT_LT(worst_pixel, 1e-3);
}

TEST(Decode, TriangulationIsExactUnderBothLensesDistortion) {
  expectExactTriangulation(sim::RigSpec());
  sim::RigSpec strong;
  strong.projector.intrinsics.distortion = {-0.25, 0.12, 1e-3, -8e-4, 0};
  expectExactTriangulation(strong);
}

// This rig's step-count samples include a point 195 mm from the camera on the projector's first
// column, where 2e-4 projector px is under 3 ulps of its float depth: the step choice allows for
// the float solve's rounding there (it used to find no count good enough and refuse the rig).
TEST(Decode, TriangulationStepsAllowForTheFloatDepthsRounding) {
  const sim::RigSpec rig = rigOfWidth(1016, 8);
  EXPECT_EQ(detail::ProjectorTriangulation(rig.model()).columnSteps(), 1);
  expectExactTriangulation(rig);
}

TEST(Decode, SaturatedPixelsAreMaskedNotMeasured) {
  sim::RigSpec rig;
  rig.camera.exposure_us *= 3;  // the brightest fringes clip
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence = compensatedSequence(rig);
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 0});
  DecodeMaps maps;
  const FrameSet frames = sim::renderFrameSet(view, sequence, 5);
  const DepthPatch patch = decoder.decode(frames, &maps);
  // Without maps the kernel decodes, with its own saturation test and its own counts.
  DecodeCounts counts;
  const DepthPatch fast = decoder.decode(frames, counts);
  std::size_t saturated = 0, clipped = 0, clipped_valid = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      bool any = false;
      for (const FrameImage& f : frames.frames) any |= std::get<Image8>(f)(u, v) == 255;
      clipped += any;
      saturated += maps.status(u, v) == DecodeStatus::kSaturated;
      clipped_valid += any && (patch.valid(u, v) || fast.valid(u, v));
    }
  EXPECT_GT(clipped, 10000u);
  EXPECT_EQ(saturated, clipped);
  EXPECT_EQ(clipped_valid, 0u);
  EXPECT_EQ(fast.validCount(), patch.validCount());
  EXPECT_EQ(counts[DecodeStatus::kSaturated], clipped);
  EXPECT_EQ(counts[DecodeStatus::kValid], fast.validCount());
}

TEST(Decode, TwelveBitFramesDecode) {
  sim::RigSpec rig;
  rig.camera.bit_depth = 12;
  const sim::ViewRenderer view(rig, sim::namedScene("plane:tilt=10,15"), 0);
  const testing::PhaseError e = testing::phaseError(rig, view, compensatedSequence(rig), 9);
  EXPECT_GT(e.pixels, 1000000u);
  EXPECT_NEAR(e.rms / e.floor, 1.0, 0.1);
}

TEST(Decode, DecodingIntoAPatchReusesItAndGivesTheSameResult) {
  const sim::RigSpec rig;
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence = compensatedSequence(rig);
  const FringeDecoder decoder(rig.model(), sequence, {.threads = 2});
  const FrameSet frames = sim::renderFrameSet(view, sequence, 5);
  const DepthPatch fresh = decoder.decode(frames);
  DepthPatch reused(rig.model().camera);
  decoder.decode(frames, reused);
  const float* before = reused.depth().data();
  decoder.decode(frames, reused);
  EXPECT_EQ(reused.depth().data(), before);
  EXPECT_EQ(reused.validCount(), fresh.validCount());
  for (std::size_t i = 0; i < fresh.depth().size(); i += 97) {
    const float a = fresh.depth()[i], b = reused.depth()[i];
    EXPECT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << i;
  }
  const DepthPatch other(CameraModel::shared(sim::defaultProjectorIntrinsics()));
  DepthPatch wrong = other;
  EXPECT_NE(errorOf([&] { decoder.decode(frames, wrong); }).find("another camera"),
            std::string::npos);
}

// Threads take chunks of rows as they finish; every row decodes alone, so the patch is the same
// for any thread count, by the kernel and by the row passes (with maps).
TEST(Decode, AnyThreadCountGivesTheSamePatch) {
  const sim::RigSpec rig;
  const sim::ViewRenderer view(rig, sim::namedScene("sphere-on-plane"), 0);
  const PatternSequence sequence = compensatedSequence(rig);
  const FrameSet frames = sim::renderFrameSet(view, sequence, 5);
  for (const bool with_maps : {false, true}) {
    DecodeMaps maps;
    const DepthPatch one = FringeDecoder(rig.model(), sequence, {.threads = 1})
                               .decode(frames, with_maps ? &maps : nullptr);
    EXPECT_GT(one.validCount(), 500000u);
    for (const int threads : {2, 3}) {
      const DepthPatch many = FringeDecoder(rig.model(), sequence, {.threads = threads})
                                  .decode(frames, with_maps ? &maps : nullptr);
      SCOPED_TRACE(std::to_string(threads) + " threads, maps " + (with_maps ? "yes" : "no"));
      testing::expectSameBits(one.depth(), many.depth(), "depth");
      testing::expectSameBits(*one.texture(), *many.texture(), "texture");
      testing::expectSameBits(*one.confidence(), *many.confidence(), "confidence");
    }
  }
}

TEST(Decode, BadInputIsAClearError) {
  const sim::RigSpec rig;
  const PatternSequence sequence = compensatedSequence(rig);
  const FringeDecoder decoder(rig.model(), sequence);
  const int w = rig.camera.intrinsics.width, h = rig.camera.intrinsics.height;
  FrameSet frames;
  frames.sequence = sequence;
  frames.frames.assign(std::size_t(sequence.count() - 1), Image8(w, h, std::uint8_t(0)));
  EXPECT_NE(errorOf([&] { decoder.decode(frames); }).find("11 frames"), std::string::npos);
  frames.frames.assign(std::size_t(sequence.count()), Image8(w / 2, h, std::uint8_t(0)));
  EXPECT_NE(errorOf([&] { decoder.decode(frames); }).find("the camera's are 1280x1024"),
            std::string::npos);
  frames.frames.assign(std::size_t(sequence.count()), Image8(w, h, std::uint8_t(0)));
  frames.sequence = PatternSequence();
  EXPECT_NE(errorOf([&] { decoder.decode(frames); }).find("is not the decoder's"),
            std::string::npos);

  EXPECT_NE(errorOf([&] {
              FringeDecoder(rig.model(), sequence, {.min_modulation = 2});
            }).find("min_modulation"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              FringeDecoder(rig.model(), sequence, {.max_period_residual = 0.5});
            }).find("max_period_residual"),
            std::string::npos);
  PatternSpec horizontal;
  horizontal.orientation = FringeOrientation::kHorizontal;
  EXPECT_NE(errorOf([&] {
              FringeDecoder(rig.model(), PatternSequence(horizontal));
            }).find("horizontal fringes alone"),
            std::string::npos);
  PatternSpec small;
  small.width = 800;
  EXPECT_NE(errorOf([&] {
              FringeDecoder(rig.model(), PatternSequence(small));
            }).find("is for a 800x1140 projector"),
            std::string::npos);
}

}  // namespace
}  // namespace gridscan
