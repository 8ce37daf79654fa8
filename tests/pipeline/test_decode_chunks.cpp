// The decoder skips unwrapping and triangulation in chunks of pixels that the masks remove: which
// chunks are live, and that a dead chunk changes nothing but the pixels it holds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "pipeline/decode/internal/phase_shift.h"
#include "pipeline/decode/internal/projector_triangulation.h"
#include "pipeline/decode/internal/simd.h"
#include "pipeline/decode/internal/temporal_unwrap.h"
#include "sim/rig_spec.h"

namespace gridscan {
namespace {

using detail::kChunk;

// Two full chunks and a part one (the row remainder), every pixel masked as dark.
constexpr int kWidth = 2 * kChunk + 7;
const detail::MaskThresholds kMask{250, 5, 10};  // saturation, dark, modulation (RMS B)

struct MaskRows {
  std::vector<float> background = std::vector<float>(kWidth, 1);  // A sums: dark
  std::vector<float> modulation = std::vector<float>(kWidth, 400);
  std::vector<float> peak = std::vector<float>(kWidth, 100);
  std::vector<std::uint8_t> live() const {
    std::vector<std::uint8_t> out((kWidth + kChunk - 1) / kChunk, 7);
    // Sums over 4 frequencies: A = sum / 4, B = sqrt(sum of B^2 / 4).
    detail::liveChunks(kMask, 0.25f, background.data(), modulation.data(), peak.data(), kWidth,
                       out.data());
    return out;
  }
};

TEST(DecodeChunks, AChunkIsLiveWhenOnePixelPassesEveryMask) {
  MaskRows rows;
  EXPECT_EQ(rows.live(), (std::vector<std::uint8_t>{0, 0, 0}));
  rows.background[kChunk + 3] = 40;  // A = 10: bright, modulated (B = 10), not saturated
  EXPECT_EQ(rows.live(), (std::vector<std::uint8_t>{0, 1, 0}));
  rows.background[kWidth - 1] = 40;  // the last pixel of the part chunk
  EXPECT_EQ(rows.live(), (std::vector<std::uint8_t>{0, 1, 1}));
}

TEST(DecodeChunks, EachMaskAloneKillsAChunk) {
  MaskRows rows;
  std::fill(rows.background.begin(), rows.background.end(), 40.0f);
  EXPECT_EQ(rows.live(), (std::vector<std::uint8_t>{1, 1, 1}));
  for (int u = 0; u < kChunk; ++u) rows.peak[std::size_t(u)] = 250;  // saturated
  for (int u = kChunk; u < 2 * kChunk; ++u)
    rows.modulation[std::size_t(u)] = 399;  // B just under 10
  EXPECT_EQ(rows.live(), (std::vector<std::uint8_t>{0, 0, 1}));
  rows.modulation[kChunk] = 400;  // B = 10 exactly is enough
  EXPECT_EQ(rows.live(), (std::vector<std::uint8_t>{0, 1, 1}));
}

TEST(DecodeChunks, DeadChunksAreNaNAndLiveOnesAsIfNoneWereDead) {
  const sim::RigSpec rig;
  PatternSpec spec;
  spec.codec = PatternCodec::kHeterodyne;
  spec.steps = 4;
  spec.periods = {20, 22, 24};
  const PatternSequence sequence(spec);
  const detail::TemporalUnwrap unwrap(sequence, PatternAxis::kU, 0.1f, 0.3f);
  const detail::ProjectorTriangulation triangulation(rig.model());

  // The wrapped phases of projector columns across the projector's width.
  const int width = rig.model().camera->width();
  const std::size_t n = std::size_t(width);
  std::vector<std::vector<float>> phase(3, std::vector<float>(n));
  for (int u = 0; u < width; ++u) {
    const double column = 100 + 0.5 * u;
    for (std::size_t f = 0; f < 3; ++f)
      phase[f][std::size_t(u)] =
          float(std::remainder(2 * M_PI * column / spec.periods[f], 2 * M_PI));
  }
  const float* phases[3] = {phase[0].data(), phase[1].data(), phase[2].data()};
  std::vector<std::uint8_t> live(n / kChunk, 1);
  live[0] = live[5] = live.back() = 0;

  std::vector<float> all(n), some(n), depth_all(n), depth_some(n);
  unwrap.unwrapRow(phases, width, nullptr, all.data());
  unwrap.unwrapRow(phases, width, live.data(), some.data());
  const int v = 500;
  triangulation.columnRow(v, all.data(), nullptr, depth_all.data());
  triangulation.columnRow(v, all.data(), live.data(), depth_some.data());

  std::size_t finite = 0;
  for (int u = 0; u < width; ++u) {
    const std::size_t i = std::size_t(u);
    finite += std::isfinite(depth_all[i]);
    if (live[i / kChunk]) {
      EXPECT_EQ(some[i], all[i]) << u;
      EXPECT_TRUE(depth_some[i] == depth_all[i] ||
                  (std::isnan(depth_some[i]) && std::isnan(depth_all[i])))
          << u;
    } else {
      EXPECT_TRUE(std::isnan(some[i])) << u;
      EXPECT_TRUE(std::isnan(depth_some[i])) << u;
    }
  }
  EXPECT_GT(finite, n / 2);  // the comparison saw real depths
}

}  // namespace
}  // namespace gridscan
