// The decoder's per-pixel helpers (pipeline/decode/internal/simd.h) for one float, the form the row
// passes use. The kernel runs the same templates on Highway vectors; DecodeKernel ties its output
// to the row passes'.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "pipeline/decode/internal/simd.h"

namespace gridscan {
namespace {

// The bound is the degree-9 minimax polynomial's (1.15e-5 rad) with float rounding: at a 20 px
// period 4e-5 projector px, under the triangulation's 2e-4 px and a thousandth of the phase noise
// (about 0.017 rad at the default noise).
TEST(DecodeSimd, Atan2IsWithinItsBoundOfTheExactOneAllAround) {
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const double angle = -std::numbers::pi + 2 * std::numbers::pi * (i + 0.5) / 100000;
    for (const double radius : {1e-3, 1.0, 3e4}) {
      const float y = float(radius * std::sin(angle)), x = float(radius * std::cos(angle));
      worst = std::max(
          worst, std::abs(double(detail::atan2Approx(y, x)) - std::atan2(double(y), double(x))));
    }
  }
  EXPECT_LT(worst, 1.2e-5);
}

TEST(DecodeSimd, Atan2TakesTheSignOfYLikeStdAtan2) {
  const float pi = std::numbers::pi_v<float>;
  EXPECT_NEAR(detail::atan2Approx(0.0f, -1.0f), pi, 2e-6);
  EXPECT_NEAR(detail::atan2Approx(-0.0f, -1.0f), -pi, 2e-6);
  EXPECT_EQ(detail::atan2Approx(0.0f, 1.0f), 0.0f);
  EXPECT_TRUE(std::signbit(detail::atan2Approx(-0.0f, 1.0f)));
  EXPECT_NEAR(detail::atan2Approx(-1.0f, 0.0f), -pi / 2, 2e-6);
  EXPECT_TRUE(std::isnan(detail::atan2Approx(0.0f, 0.0f)));
}

TEST(DecodeSimd, MinusNearestLeavesTheFractionAboutTheNearestInteger) {
  EXPECT_EQ(detail::minusNearest(3.25f), 0.25f);
  EXPECT_EQ(detail::minusNearest(3.75f), -0.25f);
  EXPECT_EQ(detail::minusNearest(-0.75f), 0.25f);
  EXPECT_EQ(detail::minusNearest(2.5f), 0.5f);  // ties to even
  EXPECT_EQ(detail::minusNearest(3.5f), -0.5f);
  EXPECT_EQ(detail::roundNearest(-2.5f), -2.0f);
  EXPECT_TRUE(std::isnan(detail::minusNearest(std::numeric_limits<float>::quiet_NaN())));
}

TEST(DecodeSimd, LargerAndSmallerKeepTheirOperandOrderForNaN) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(detail::larger(1.0f, 2.0f), 2.0f);
  EXPECT_EQ(detail::smaller(1.0f, 2.0f), 1.0f);
  EXPECT_TRUE(std::isnan(detail::larger(nan, 1.0f)));  // a < b is false: a
  EXPECT_EQ(detail::larger(1.0f, nan), 1.0f);
  EXPECT_EQ(detail::smaller(nan, 1.0f), 1.0f);  // a < b is false: b
  EXPECT_TRUE(std::isnan(detail::smaller(1.0f, nan)));
}

}  // namespace
}  // namespace gridscan
