// Overlap removal and averaging on the simulator's `part` turntable (8 views, truth poses, the
// camera binned 2x for speed): what it removes, that it leaves no hole, that the mean stays on the
// surface and takes the noise down.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/geometry/nearest_point.h"
#include "pipeline/merge/overlap_removal.h"
#include "tests/pipeline/part_views.h"

namespace gridscan {
namespace {

class OverlapRemoval : public ::testing::Test {
 protected:
  // The truth depth of every view, cast once for the suite.
  // The truth depth of every view, cast once for the suite, and its overlaps removed on two
  // threads.
  static void SetUpTestSuite() {
    near_edges_ = new std::vector<Grid<std::uint8_t>>;
    truth_ = new std::vector<DepthPatch>(testing::partTruthViews(8, near_edges_, kNearEdge, 2));
    removed_ = new std::vector<DepthPatch>(*truth_);
    OverlapOptions options;
    options.threads = 2;
    report_ = new OverlapReport(removeOverlaps(*removed_, options));
  }
  static void TearDownTestSuite() {
    delete truth_;
    delete removed_;
    delete report_;
    delete near_edges_;
    near_edges_ = nullptr;
    truth_ = removed_ = nullptr;
    report_ = nullptr;
  }
  // The normals are compared as 9x9 means, so a crease reaches 4 pixels into them; and a
  // triangle bridging it reaches one more.
  static constexpr int kNearEdge = 5;
  static std::vector<DepthPatch>* truth_;
  static std::vector<Grid<std::uint8_t>>* near_edges_;
  static std::vector<DepthPatch>* removed_;
  static OverlapReport* report_;
};
std::vector<DepthPatch>* OverlapRemoval::truth_ = nullptr;
std::vector<DepthPatch>* OverlapRemoval::removed_ = nullptr;
std::vector<Grid<std::uint8_t>>* OverlapRemoval::near_edges_ = nullptr;
OverlapReport* OverlapRemoval::report_ = nullptr;

std::size_t validCount(const std::vector<DepthPatch>& patches) {
  std::size_t n = 0;
  for (const DepthPatch& p : patches) n += p.validCount();
  return n;
}

// Points of each patch that have a point of another patch within `distance` mm.
std::size_t pointsNearAnother(const std::vector<DepthPatch>& patches, float distance) {
  NearestPointOptions options;
  options.window = 5;
  options.max_distance = distance;
  std::size_t near = 0;
  for (std::size_t j = 0; j < patches.size(); ++j) {
    Grid<std::uint8_t> hit(patches[j].width(), patches[j].height(), 0);
    for (std::size_t i = 0; i < patches.size(); ++i) {
      if (i == j) continue;
      const NearestPoints found = nearestPoints(patches[j], patches[i], options);
      for (std::size_t k = 0; k < hit.size(); ++k) hit[k] |= found.index[k] >= 0;
    }
    for (std::size_t k = 0; k < hit.size(); ++k) near += hit[k];
  }
  return near;
}

TEST(OverlapRemovalOptions, AreCheckedBeforeAnythingChanges) {
  std::vector<DepthPatch> patches = testing::partTruthViews(2, nullptr, 0, 2);
  const std::size_t before = validCount(patches);
  OverlapOptions bad;
  bad.max_distance = 0;
  EXPECT_THROW(removeOverlaps(patches, bad), Error);
  bad = {};
  bad.max_normal_angle_deg = 190;
  EXPECT_THROW(removeOverlaps(patches, bad), Error);
  bad = {};
  bad.threads = -1;
  EXPECT_THROW(removeOverlaps(patches, bad), Error);
  bad = {};
  bad.connectivity.max_slope = 0;
  EXPECT_THROW(removeOverlaps(patches, bad), Error);
  EXPECT_EQ(validCount(patches), before);
}

TEST_F(OverlapRemoval, RemovesTheDoublesLeavesNoHoleAndKeepsExactPointsOnTheSurface) {
  const std::vector<DepthPatch>& patches = *removed_;
  const std::vector<DepthPatch>& truth = *truth_;
  const OverlapReport& report = *report_;
  ASSERT_EQ(report.patches.size(), patches.size());
  std::size_t points = 0, masked = 0;
  for (std::size_t j = 0; j < patches.size(); ++j) {
    const OverlapPatchCounts& c = report.patches[j];
    std::printf("view %zu: %zu points, %zu masked, %zu averaged\n", j, c.points, c.masked,
                c.averaged);
    EXPECT_EQ(c.points, truth[j].validCount());
    EXPECT_EQ(c.points - c.masked, patches[j].validCount());
    points += c.points, masked += c.masked;
  }
  // A turntable's neighbours overlap: each view meets at least the two next to it.
  EXPECT_GE(report.overlapping_pairs, 2 * patches.size());
  EXPECT_GT(masked, points / 10);

  // Doubles: points with another patch's point closer than a quarter of the sampling (the
  // footprint of a pixel at 450 mm, the far side of the part), which two samplings of one surface
  // mostly have, and one sampling never.
  const float close = 0.25f * 450.0f / float(truth[0].camera().intrinsics().fx);
  const std::size_t doubles_before = pointsNearAnother(truth, close);
  const std::size_t doubles_after = pointsNearAnother(patches, close);
  std::printf("points within %.2f mm of another patch's: %zu before, %zu after\n", close,
              doubles_before, doubles_after);
  EXPECT_LT(doubles_after, doubles_before / 10);

  // No hole: every masked point has a kept point of another patch within reach of the triangle
  // that beat it, whose kept vertex is at most a few footprints away (edges span up to
  // connectivity's max_slope footprints in depth, so 8 footprints bounds a vertex's distance).
  std::size_t uncovered = 0, checked = 0;
  for (std::size_t j = 0; j < patches.size(); ++j) {
    DepthPatch removed = truth[j];
    for (std::size_t k = 0; k < removed.depth().size(); ++k)
      if (!std::isnan(patches[j].depth()[k])) removed.depth()[k] = std::nanf("");
    std::vector<std::uint8_t> found(removed.depth().size(), 0);
    const float footprint = 450.0f / float(removed.camera().intrinsics().fx);
    NearestPointOptions search;
    search.window = 7;
    search.max_distance = 8 * footprint;
    for (std::size_t i = 0; i < patches.size(); ++i) {
      if (i == j) continue;
      const NearestPoints near = nearestPoints(removed, patches[i], search);
      for (std::size_t k = 0; k < found.size(); ++k) found[k] |= near.index[k] >= 0;
    }
    for (std::size_t k = 0; k < found.size(); ++k)
      if (removed.valid(int(k % removed.width()), int(k / removed.width())))
        ++checked, uncovered += !found[k];
  }
  std::printf("masked points with no kept point near: %zu of %zu\n", uncovered, checked);
  EXPECT_EQ(checked, masked);
  EXPECT_EQ(uncovered, 0u);

  // Noise-free, a point's mean is its own depth and the depths that other patches' triangles give
  // along its ray: those differ from the surface by the triangles' chord error, none on the part's
  // planes and at most s^2 / 8R on its holes' walls, for sampling s (a footprint at 450 mm, the far
  // side) and the narrowest hole's radius R = 3 mm. So away from edges the RMS stays below that
  // bound. Within a few pixels of a crease (a step's edge) the smoothed normals no longer tell the
  // faces apart, and a triangle that bridges the crease is averaged in: up to about half its size
  // off, under 1.5 footprints. Beside that band a few points are off by more than 10 um, a share
  // that grows with the pixel like the band's (1 in 36,000 at full resolution, 1 in 7,000 binned
  // 2x); a failure of the averaging would put most of the surface there.
  const double footprint = 450.0 / truth[0].camera().intrinsics().fx;
  const double chord = footprint * footprint / (8 * 3.0);
  double sum2 = 0, worst = 0, worst_near = 0;
  std::size_t n = 0, over_10um = 0, over_10um_away = 0;
  for (std::size_t j = 0; j < patches.size(); ++j)
    for (std::size_t k = 0; k < patches[j].depth().size(); ++k) {
      const float z = patches[j].depth()[k];
      if (std::isnan(z)) continue;
      const double e = std::abs(double(z) - (*truth_)[j].depth()[k]);
      over_10um += e > 1e-2;
      if ((*near_edges_)[j][k]) {
        worst_near = std::max(worst_near, e);
        continue;
      }
      sum2 += e * e, worst = std::max(worst, e), ++n;
      over_10um_away += e > 1e-2;
    }
  const double rms = std::sqrt(sum2 / double(n));
  std::printf(
      "kept points away from edges: depth RMS %.3g mm, worst %.3g mm, %zu of %zu over 10 um; "
      "near edges: worst %.3g mm, %zu over 10 um\n",
      rms, worst, over_10um_away, n, worst_near, over_10um - over_10um_away);
  EXPECT_LT(rms, chord);
  EXPECT_LT(over_10um_away, n / 5000);
  EXPECT_LT(worst_near, 1.5 * footprint);
}

TEST(OverlapRemovalNoise, AveragingTakesItDown) {
  // Three neighbouring views: every averaged point has the pairs and triples of a full turntable,
  // at three eighths of its cost (the suite runs under ASan too).
  const std::vector<DepthPatch> truth = testing::partTruthViews(3, nullptr, 0, 2);
  std::vector<DepthPatch> patches = truth;
  const float sigma = 0.02f;  // mm, about the decoder's floor on this rig
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, sigma);
  for (DepthPatch& p : patches)
    for (std::size_t k = 0; k < p.depth().size(); ++k) p.depth()[k] += noise(rng);
  const std::vector<DepthPatch> noisy = patches;
  const OverlapReport report = removeOverlaps(patches);
  // Over the points that took another patch's depth into their mean: with two measurements of
  // equal weight, one the point's own (variance sigma^2) and one interpolated in a triangle
  // (sigma^2 times the sum of the squared barycentric weights, 1/2 on average), the mean's
  // variance is (1 + 1/2) / 4 sigma^2, an RMS of 0.61 sigma; unequal weights or three patches move
  // it, never up to sigma. So the averaged points must be clearly better than single ones.
  double before2 = 0, after2 = 0;
  std::size_t n = 0;
  for (std::size_t j = 0; j < patches.size(); ++j)
    for (std::size_t k = 0; k < patches[j].depth().size(); ++k) {
      const float z = patches[j].depth()[k];
      if (std::isnan(z) || z == noisy[j].depth()[k]) continue;
      const double exact = truth[j].depth()[k];
      before2 += std::pow(noisy[j].depth()[k] - exact, 2);
      after2 += std::pow(z - exact, 2);
      ++n;
    }
  std::size_t averaged = 0;
  for (const OverlapPatchCounts& c : report.patches) averaged += c.averaged;
  ASSERT_GT(n, averaged / 2);
  const double before = std::sqrt(before2 / double(n)), after = std::sqrt(after2 / double(n));
  std::printf("averaged points: RMS %.4f mm before, %.4f mm after (%.2f sigma)\n", before, after,
              after / sigma);
  EXPECT_NEAR(before, sigma, 0.05 * sigma);
  EXPECT_LT(after, 0.8 * sigma);
}

TEST(OverlapRemovalThreads, AnyCountGivesTheSameDepths) {
  // Two neighbouring views (cheaper than eight), on one thread and on three.
  std::vector<DepthPatch> one = testing::partTruthViews(2, nullptr, 0, 2), two = one;
  OverlapOptions options;
  options.threads = 1;
  removeOverlaps(one, options);
  options.threads = 3;
  removeOverlaps(two, options);
  for (std::size_t j = 0; j < one.size(); ++j)
    for (std::size_t k = 0; k < one[j].depth().size(); ++k) {
      const float a = one[j].depth()[k], b = two[j].depth()[k];
      ASSERT_TRUE((std::isnan(a) && std::isnan(b)) || a == b) << "view " << j << " pixel " << k;
    }
}

}  // namespace
}  // namespace gridscan
