// The compact 16-bit depth encoding: round trips within the documented bound, NaN kept, and
// out-of-range depths rejected, never clamped.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "pipeline/core/error.h"
#include "pipeline/io/depth_u16.h"
#include "sim/scaled_sensor.h"
#include "sim/sphere_on_plane.h"

namespace gridscan {
namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// The default camera at a quarter of its resolution: the same lens and field of view with 16 times
// fewer pixels, so the scene renders quickly in Debug+ASan builds.
CameraIntrinsics quarterDefaultCamera() {
  return sim::withSensor(sim::RigSpec{}, 320, 256).camera.intrinsics;
}

// The bound documented in depth_u16.h.
double bound(double d, double scale) {
  return (scale / 2 + 0x1p-24 * std::abs(d)) * (1 + 0x1p-20) + 0x1p-150;
}

// Checks every pixel of a round trip and returns the largest error as a fraction of the simple
// bound scale/2 + 2^-24 |d|.
double checkRoundTrip(const Grid<float>& depth, const DepthU16& encoded) {
  const Grid<float> decoded = decodeDepthU16(encoded);
  EXPECT_EQ(decoded.width(), depth.width());
  EXPECT_EQ(decoded.height(), depth.height());
  double worst = 0;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const double d = depth[i];
    if (std::isnan(d)) {
      EXPECT_EQ(encoded.code[i], 0) << "pixel " << i;
      EXPECT_TRUE(std::isnan(decoded[i])) << "pixel " << i;
      continue;
    }
    EXPECT_NE(encoded.code[i], 0) << "pixel " << i;
    const double error = std::abs(double(decoded[i]) - d);
    EXPECT_LE(error, bound(d, encoded.scale)) << "pixel " << i << " depth " << d;
    worst = std::max(worst, error / (encoded.scale / 2 + 0x1p-24 * std::abs(d)));
  }
  return worst;
}

Grid<float> randomDepth(int width, int height, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> depth(150.0f, 1200.0f);
  std::bernoulli_distribution missing(0.1);
  Grid<float> grid(width, height);
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i] = missing(random) ? kNaN : depth(random);
  return grid;
}

TEST(DepthU16, RandomDepthsRoundTripWithinTheBound) {
  const Grid<float> depth = randomDepth(640, 480, 1);
  const DepthU16 encoded = encodeDepthU16(depth);
  const double worst = checkRoundTrip(depth, encoded);
  EXPECT_LE(worst, 1.0 + 0x1p-19);
  EXPECT_GT(worst, 0.9);  // the bound is tight, not loose
  std::uint16_t lo = 65535, hi = 0;
  for (std::size_t i = 0; i < depth.size(); ++i)
    if (encoded.code[i]) lo = std::min(lo, encoded.code[i]), hi = std::max(hi, encoded.code[i]);
  EXPECT_EQ(lo, 1);  // the minimum maps to code 1 and the maximum to 65535
  EXPECT_EQ(hi, 65535);
}

TEST(DepthU16, AnalyticSceneRoundTripsWithinTheBound) {
  const DepthPatch patch =
      sim::renderDepth(sim::SphereOnPlane{}, CameraModel::shared(quarterDefaultCamera()));
  const DepthU16 encoded = encodeDepthU16(patch.depth());
  // The scene spans 360..450 mm, so a step is about 90 / 65534 mm.
  EXPECT_NEAR(encoded.scale, 90.0 / 65534, 1e-4);
  EXPECT_LE(checkRoundTrip(patch.depth(), encoded), 1.0 + 0x1p-19);
}

TEST(DepthU16, ExplicitScaleRoundTripsAndRejectsWhatItCannotRepresent) {
  Grid<float> depth = randomDepth(64, 48, 2);
  const double scale = 0.02, offset = 100.0;  // represents [100.01, 1410.71) mm
  EXPECT_LE(checkRoundTrip(depth, encodeDepthU16(depth, scale, offset)), 1.0 + 0x1p-19);

  for (const float bad : {1500.0f, 99.0f, 100.0f}) {  // above, below, and what would be code 0
    Grid<float> with_bad = depth;
    with_bad(7, 5) = bad;
    try {
      encodeDepthU16(with_bad, scale, offset);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::to_string(int(bad))), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("(7, 5)"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(encodeDepthU16(depth, 0.0, offset), Error);
  EXPECT_THROW(encodeDepthU16(depth, -1.0, offset), Error);
  EXPECT_THROW(encodeDepthU16(depth, std::nan(""), offset), Error);
  EXPECT_THROW(encodeDepthU16(depth, scale, std::numeric_limits<double>::infinity()), Error);
}

TEST(DepthU16, ConstantAndEmptyGridsWork) {
  Grid<float> constant(8, 6, 450.25f);
  constant(1, 1) = kNaN;
  const DepthU16 encoded = encodeDepthU16(constant);
  EXPECT_GT(encoded.scale, 0);
  const Grid<float> decoded = decodeDepthU16(encoded);
  EXPECT_TRUE(std::isnan(decoded(1, 1)));
  EXPECT_EQ(decoded(0, 0), 450.25f);
  checkRoundTrip(constant, encoded);

  const Grid<float> empty(8, 6, kNaN);
  const DepthU16 none = encodeDepthU16(empty);
  checkRoundTrip(empty, none);
}

TEST(DepthU16, InfinityIsRejected) {
  Grid<float> depth = randomDepth(16, 12, 3);
  depth(3, 4) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(encodeDepthU16(depth), Error);
  EXPECT_THROW(encodeDepthU16(depth, 0.02, 100.0), Error);
  depth(3, 4) = -std::numeric_limits<float>::infinity();
  try {
    encodeDepthU16(depth);
    ADD_FAILURE() << "-inf was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("(3, 4)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gridscan
