#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <numbers>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan {
namespace {

// The message of the gridscan::Error that `text` throws, or "" when it parses.
std::string parseError(const std::string& text) {
  try {
    PatternSequence::parse(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PatternSequence, DefaultIsThreeFrequencyHeterodyneWithFourSteps) {
  const PatternSequence seq;
  ASSERT_EQ(seq.count(), 12);
  EXPECT_EQ(seq.text(), "het:steps=4;periods=20,22,24;orient=v;bits=8;gamma=1;size=912x1140");
  for (int k = 0; k < 12; ++k) {
    const PatternInfo& info = seq.info(k);
    EXPECT_EQ(info.kind, PatternKind::kPhase);
    EXPECT_EQ(info.axis, PatternAxis::kU);
    EXPECT_EQ(info.frequency, k / 4);
    EXPECT_EQ(info.step, k % 4);
    EXPECT_DOUBLE_EQ(info.phase_offset, std::numbers::pi / 2 * (k % 4));
    EXPECT_EQ(info.period, 20 + 2 * (k / 4));
  }
  EXPECT_DOUBLE_EQ(seq.unambiguousRange(PatternAxis::kU), 1320);
}

TEST(PatternSequence, TextRoundTripsForEveryCodecAndOption) {
  for (const char* text : {
           "het:steps=3;periods=20,22,24;orient=v;bits=8;gamma=1;size=912x1140",
           "het:steps=8;periods=12.5,14,16;orient=vh;bits=12;gamma=2.2;size=1280x800",
           "nt:steps=4;periods=9,11,13;orient=h;bits=10;gamma=1;size=912x1140",
           "gray:steps=5;periods=16;orient=vh;bits=8;gamma=1.8;size=912x1140",
       }) {
    const PatternSequence seq = PatternSequence::parse(text);
    EXPECT_EQ(seq.text(), text);
    EXPECT_EQ(PatternSequence::parse(seq.text()), seq);
  }
}

// white=1 appends one full-drive pattern after the fringes (whatever the gamma), written back only
// when set, so every other sequence keeps its text.
TEST(PatternSequence, WhiteAppendsAFullDrivePatternAfterTheFringes) {
  const PatternSequence plain = PatternSequence::parse("het:orient=vh;gamma=2.2");
  const PatternSequence seq = PatternSequence::parse("het:orient=vh;gamma=2.2;white=1");
  ASSERT_EQ(seq.count(), plain.count() + 1);
  EXPECT_EQ(seq.text(), plain.text() + ";white=1");
  EXPECT_EQ(PatternSequence::parse(seq.text()), seq);
  EXPECT_EQ(PatternSequence::parse("het:white=0"), PatternSequence());
  EXPECT_EQ(seq.whiteIndex(), seq.count() - 1);
  EXPECT_EQ(plain.whiteIndex(), -1);
  EXPECT_EQ(seq.withoutWhite(), plain);
  for (int k = 0; k < plain.count(); ++k) EXPECT_EQ(seq.info(k), plain.info(k));
  EXPECT_EQ(seq.info(seq.whiteIndex()).kind, PatternKind::kWhite);
  EXPECT_STREQ(patternKindName(PatternKind::kWhite), "white");
  const Image16 white = seq.image(seq.whiteIndex());
  for (int v = 0; v < white.height(); v += 37)
    for (int u = 0; u < white.width(); u += 41) ASSERT_EQ(white(u, v), seq.maxLevel());
  EXPECT_NE(parseError("het:white=yes").find("white: expected 0 or 1, got \"yes\""),
            std::string::npos);
}

TEST(PatternSequence, OmittedFieldsTakeTheDefaults) {
  EXPECT_EQ(PatternSequence::parse("het"), PatternSequence());
  const PatternSequence nt = PatternSequence::parse("nt:steps=3");
  EXPECT_EQ(nt.spec().periods, defaultPeriods(PatternCodec::kNumberTheoretic));
  EXPECT_EQ(nt.count(), 9);
  EXPECT_DOUBLE_EQ(nt.unambiguousRange(PatternAxis::kU), 9 * 11 * 13);
}

TEST(PatternSequence, BadTextNamesTheFieldAndTheValidValues) {
  struct Case {
    const char* text;
    const char* expect;
  };
  for (const Case& c : {
           Case{"", "codec: unknown codec \"\" (valid: het, nt, gray)"},
           Case{"psx:steps=4", "codec: unknown codec \"psx\" (valid: het, nt, gray)"},
           Case{"het:step=4",
                "step: unknown key (valid: steps, periods, orient, bits, gamma, size, white)"},
           Case{"het:steps", "steps: expected key=value"},
           Case{"het:steps=four", "steps: expected an integer, got \"four\""},
           Case{"het:steps=2", "steps: expected 3..64, got 2"},
           Case{"het:steps=4;steps=5", "steps: given twice"},
           Case{"het:bits=9", "bits: expected 8, 10 or 12, got 9"},
           Case{"het:gamma=0", "gamma: expected 0.2..5"},
           Case{"het:orient=x", "orient: expected v, h or vh, got \"x\""},
           Case{"het:size=912", "size: expected WIDTHxHEIGHT"},
           Case{"het:periods=20,,24", "periods: expected a number, got \"\""},
           Case{"het:periods=24,22,20", "periods: het periods must be strictly ascending"},
           Case{"het:periods=18,21,24",
                "periods: the synthetic period 504 must cover the projector's 912"},
           Case{"het:periods=20", "periods: het needs 2..8 periods, got 1"},
           Case{"nt:periods=9,12",
                "periods: nt periods must be pairwise coprime, 9 and 12 are not"},
           Case{"nt:periods=9.5,11", "periods: nt periods must be integers, got 9.5"},
           Case{"nt:periods=9,11", "periods: their product 99 must cover the projector's 912"},
           Case{"nt:periods=9,11,13;orient=h;size=912x2000",
                "product 1287 must cover the projector's 2000"},
           Case{"gray:periods=16,32", "periods: gray needs exactly one period, got 2"},
           Case{"gray:periods=1000",
                "periods: the gray period must be shorter than the projector's 912"},
       }) {
    const std::string message = parseError(c.text);
    EXPECT_NE(message.find(std::string("pattern sequence \"") + c.text + "\""), std::string::npos)
        << message;
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.text << " -> " << message;
  }
}

TEST(PatternSequence, PatternIndexOutOfRangeThrows) {
  const PatternSequence seq;
  EXPECT_THROW(seq.info(12), Error);
  EXPECT_THROW(seq.intensity(-1, 0, 0), Error);
}

TEST(PatternSequence, LeastSquaresPhaseOfTheStepsIsTheProjectorCoordinate) {
  for (const int steps : {3, 4, 8}) {
    const PatternSequence seq(PatternSpec{.steps = steps});
    for (const double u : {0.0, 3.3, 17.25, 450.0, 911.0}) {
      for (int f = 0; f < 3; ++f) {
        double s = 0, c = 0;
        for (int n = 0; n < steps; ++n) {
          const int k = f * steps + n;
          const double delta = seq.info(k).phase_offset;
          const double i = seq.intensity(k, u, 123.0);
          s += i * std::sin(delta);
          c += i * std::cos(delta);
        }
        const double period = seq.spec().periods[std::size_t(f)];
        double expected = std::fmod(2 * std::numbers::pi * u / period, 2 * std::numbers::pi);
        double phase = std::atan2(s, c);
        if (phase < 0) phase += 2 * std::numbers::pi;
        if (expected - phase > std::numbers::pi) phase += 2 * std::numbers::pi;
        EXPECT_NEAR(phase, expected, 1e-12) << "steps " << steps << " u " << u;
      }
    }
  }
}

TEST(PatternSequence, GrayCodeGivesTheFringeOrderAndTheComplementTheHalfOrder) {
  const PatternSequence seq = PatternSequence::parse("gray:steps=4;periods=16");
  const int g = seq.grayBits(PatternAxis::kU);
  ASSERT_EQ(g, 6);  // ceil(912 / 16) = 57 orders
  ASSERT_EQ(seq.count(), g + 1 + 4);
  EXPECT_DOUBLE_EQ(seq.unambiguousRange(PatternAxis::kU), 1024);
  for (int b = 0; b <= g; ++b) {
    EXPECT_EQ(seq.info(b).kind, PatternKind::kGray);
    EXPECT_EQ(seq.info(b).gray_bit, b);
  }
  EXPECT_EQ(seq.info(g + 1).kind, PatternKind::kPhase);
  std::uint32_t previous = 0;
  for (int u = 0; u < 912; ++u) {
    std::uint32_t code = 0;
    for (int b = 0; b < g; ++b) code = code << 1 | seq.level(b, u, 0) / 255u;
    const std::uint32_t longer = code << 1 | seq.level(g, u, 0) / 255u;
    EXPECT_EQ(PatternSequence::grayDecode(code), std::uint32_t(u / 16)) << u;
    EXPECT_EQ(PatternSequence::grayDecode(longer), std::uint32_t(u / 8)) << u;
    if (u > 0) {
      EXPECT_LE(std::popcount(longer ^ previous), 1) << u;
    }
    previous = longer;
  }
}

TEST(PatternSequence, GammaPreCompensationInvertsThePowerLaw) {
  const PatternSequence plain, compensated(PatternSpec{.gamma = 2.2});
  for (int k = 0; k < plain.count(); ++k)
    for (const double u : {1.0, 7.5, 300.2})
      EXPECT_NEAR(std::pow(compensated.intensity(k, u, 0), 2.2), plain.intensity(k, u, 0), 1e-12);
}

TEST(PatternSequence, ImagesQuantiseToTheBitDepthAlongTheirAxis) {
  const PatternSequence seq =
      PatternSequence::parse("het:orient=vh;bits=12;size=320x240;periods=20,22,24");
  ASSERT_EQ(seq.count(), 24);
  EXPECT_EQ(seq.maxLevel(), 4095);
  for (const int k : {1, 13}) {
    const Image16 image = seq.image(k);
    ASSERT_EQ(image.width(), 320);
    ASSERT_EQ(image.height(), 240);
    const bool along_u = seq.info(k).axis == PatternAxis::kU;
    EXPECT_EQ(along_u, k < 12);
    for (int v = 0; v < 240; v += 7)
      for (int u = 0; u < 320; u += 5) {
        const std::uint16_t level = image(u, v);
        EXPECT_EQ(level, std::lround(seq.intensity(k, u, v) * 4095));
        EXPECT_EQ(level, seq.profile(k)[std::size_t(along_u ? u : v)]);
      }
  }
}

TEST(PatternSequence, GrayCodeRoundTrips) {
  for (std::uint32_t n : {0u, 1u, 2u, 57u, 1023u, 65535u, 0xdeadbeefu})
    EXPECT_EQ(PatternSequence::grayDecode(PatternSequence::grayEncode(n)), n);
}

}  // namespace
}  // namespace gridscan
