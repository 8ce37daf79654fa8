#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "sim/projector_light.h"

namespace gridscan::sim {
namespace {

TEST(LightTable, UnblurredTableIsThePixelStaircase) {
  LightTable layout(8, 0.0);
  const std::vector<float> light = {0.1f, 0.9f, 0.3f, 0.5f, 0.0f, 1.0f, 0.2f, 0.7f};
  std::vector<float> table;
  layout.build(light, table);
  const float scale = LightTable::kSubsamples;
  for (int j = 0; j < 8; ++j)
    for (const double c : {j - 0.5, j - 0.2, j + 0.0, j + 0.4})
      EXPECT_FLOAT_EQ(LightTable::at(table.data(), float(c) * scale + layout.offset()),
                      light[std::size_t(j)])
          << "c " << c;
}

TEST(LightTable, BlurConservesLightAndDampsAFringeAsTheGaussianDoes) {
  // A sinusoid of period P through a box of one pixel and a Gaussian of sigma keeps
  // sinc(1 / P) * exp(-2 pi^2 sigma^2 / P^2) of its amplitude.
  const int extent = 400;
  const double period = 16, sigma = 1.5;
  std::vector<float> light(extent);
  for (int j = 0; j < extent; ++j)
    light[std::size_t(j)] = float(0.5 + 0.5 * std::cos(2 * std::numbers::pi * j / period));
  LightTable layout(extent, sigma);
  std::vector<float> table;
  layout.build(light, table);
  const double x = std::numbers::pi / period;
  // Sampled pixels, not a continuous box: the discrete sum of the box's samples is what the DMD
  // shows, so the box factor applies to the pixel footprint only.
  const double expected =
      std::sin(x) / x * std::exp(-2 * std::pow(std::numbers::pi * sigma / period, 2));
  double lo = 1, hi = 0;
  for (double c = 100; c < 300; c += 0.0625) {
    const double value =
        LightTable::at(table.data(), float(c * LightTable::kSubsamples) + layout.offset());
    lo = std::min(lo, value), hi = std::max(hi, value);
  }
  EXPECT_NEAR((lo + hi) / 2, 0.5, 1e-4);
  EXPECT_NEAR((hi - lo) / 2, 0.5 * expected, 2e-3);
}

TEST(LightTable, LightCurveAddsBlackLevelAndAppliesGamma) {
  ProjectorSpec p;
  p.black_level = 0.01, p.contrast = 0.9, p.gamma = 2.2;
  EXPECT_DOUBLE_EQ(projectorLight(p, 0), 0.01);
  EXPECT_DOUBLE_EQ(projectorLight(p, 1), 0.91);
  EXPECT_DOUBLE_EQ(projectorLight(p, 0.5), 0.01 + 0.9 * std::pow(0.5, 2.2));
}

}  // namespace
}  // namespace gridscan::sim
