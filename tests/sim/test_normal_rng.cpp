#include <gtest/gtest.h>

#include <cmath>

#include "sim/normal_rng.h"

namespace gridscan::sim {
namespace {

TEST(NormalRng, MomentsAndTailsAreThoseOfAStandardNormal) {
  NormalRng rng(42);
  constexpr int kSamples = 4'000'000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond2 = 0, beyond3 = 0, beyond4 = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double z = rng();
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
    beyond2 += std::abs(z) > 2;
    beyond3 += std::abs(z) > 3;
    beyond4 += std::abs(z) > 4;
  }
  EXPECT_NEAR(sum / kSamples, 0, 2e-3);
  EXPECT_NEAR(sum2 / kSamples, 1, 3e-3);
  EXPECT_NEAR(sum4 / kSamples, 3, 3e-2);
  // P(|z| > 2, 3, 4) = 0.0455, 0.0027, 6.33e-5; the bounds are about 4 standard errors.
  EXPECT_NEAR(double(beyond2) / kSamples, 0.04550, 4e-4);
  EXPECT_NEAR(double(beyond3) / kSamples, 0.002700, 1.1e-4);
  EXPECT_NEAR(double(beyond4) / kSamples, 6.33e-5, 1.6e-5);
}

TEST(NormalRng, SameSeedSameStreamAndMixedSeedsDiffer) {
  NormalRng a(7), b(7), c(NormalRng::mix(7, 1));
  int same = 0;
  for (int i = 0; i < 1000; ++i) {
    const float x = a(), y = b(), z = c();
    EXPECT_EQ(x, y);
    same += x == z;
  }
  EXPECT_LT(same, 5);
  EXPECT_NE(NormalRng::mix(1, 2), NormalRng::mix(2, 1));
}

}  // namespace
}  // namespace gridscan::sim
