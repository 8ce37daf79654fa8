// The merge of the `part` turntable's 8 views (truth depths at true poses, overlaps removed, the
// camera binned 2x for speed) into one mesh, checked through its PLY file read back: no triangle
// lies on another patch's, how much of the surface the seams leave open, and the file itself.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/merged_ply.h"
#include "pipeline/io/ply_read.h"
#include "pipeline/merge/merged_mesh.h"
#include "pipeline/merge/overlap_removal.h"
#include "tests/pipeline/part_views.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

// Triangles of a mesh in world coordinates, found by point through a grid of cubic cells (each
// triangle listed in every cell its bounding box touches): independent of the merge's own
// projective search.
class TriangleIndex {
 public:
  TriangleIndex(const PlyData& mesh, float cell) : mesh_(mesh), cell_(cell) {
    for (std::uint32_t t = 0; t < mesh.faces.size(); ++t) {
      Eigen::Vector3f lo = vertex(t, 0), hi = lo;
      for (int k = 1; k < 3; ++k) lo = lo.cwiseMin(vertex(t, k)), hi = hi.cwiseMax(vertex(t, k));
      const Eigen::Vector3i a = cellOf(lo), b = cellOf(hi);
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z) entries_.push_back({key({x, y, z}), t});
    }
    std::sort(entries_.begin(), entries_.end(), [](const Entry& l, const Entry& r) {
      return l.key < r.key || (l.key == r.key && l.t < r.t);
    });
  }

  // Calls visit(t) for each triangle that holds q within `distance` of its plane (once for each
  // cell within `distance` of q that lists it: the table top lies on a cell boundary).
  template <typename Visit>
  void holding(const Eigen::Vector3f& q, float distance, Visit&& visit) const {
    const Eigen::Vector3i a = cellOf(q - Eigen::Vector3f::Constant(distance)),
                          b = cellOf(q + Eigen::Vector3f::Constant(distance));
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int z = a.z(); z <= b.z(); ++z) holdingIn(key({x, y, z}), q, distance, visit);
  }

  template <typename Visit>
  void holdingIn(std::uint64_t k, const Eigen::Vector3f& q, float distance, Visit& visit) const {
    auto it = std::lower_bound(entries_.begin(), entries_.end(), Entry{k, 0},
                               [](const Entry& l, const Entry& r) { return l.key < r.key; });
    for (; it != entries_.end() && it->key == k; ++it) {
      const Eigen::Vector3f p0 = vertex(it->t, 0), e1 = vertex(it->t, 1) - p0,
                            e2 = vertex(it->t, 2) - p0, r = q - p0;
      const Eigen::Vector3f n = e1.cross(e2);
      const float area2 = n.squaredNorm();
      if (!(area2 > 0)) continue;
      if (std::abs(n.dot(r)) > distance * std::sqrt(area2)) continue;
      // Barycentric coordinates of q's projection on the plane.
      const float b1 = e1.cross(r).dot(n) / area2, b2 = r.cross(e2).dot(n) / area2;
      constexpr float kEdge = -1e-4f;
      if (b1 >= kEdge && b2 >= kEdge && 1 - b1 - b2 >= kEdge) visit(it->t);
    }
  }

  // Distance from q to the nearest vertex of the triangles in its cell and the 26 around it
  // (infinity when there is none).
  float nearestVertex(const Eigen::Vector3f& q) const {
    float best = INFINITY;
    const Eigen::Vector3i c = cellOf(q);
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z) {
          const std::uint64_t k = key(c + Eigen::Vector3i(x, y, z));
          auto it = std::lower_bound(entries_.begin(), entries_.end(), Entry{k, 0},
                                     [](const Entry& l, const Entry& r) { return l.key < r.key; });
          for (; it != entries_.end() && it->key == k; ++it)
            for (int v = 0; v < 3; ++v) best = std::min(best, (vertex(it->t, v) - q).norm());
        }
    return best;
  }

  Eigen::Vector3f vertex(std::uint32_t t, int k) const { return mesh_.vertices[mesh_.faces[t][k]]; }

 private:
  struct Entry {
    std::uint64_t key;
    std::uint32_t t;
  };
  Eigen::Vector3i cellOf(const Eigen::Vector3f& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    const auto part = [](int v) { return std::uint64_t(std::uint32_t(v + (1 << 20))) & 0x1fffff; };
    return part(c.x()) << 42 | part(c.y()) << 21 | part(c.z());
  }

  const PlyData& mesh_;
  float cell_;
  std::vector<Entry> entries_;
};

class MergedMeshTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    truth_ = new std::vector<DepthPatch>(testing::partTruthViews(8, nullptr, 0, 2));
    cleaned_ = new std::vector<DepthPatch>(*truth_);
    OverlapOptions overlap;
    overlap.threads = 2;
    removeOverlaps(*cleaned_, overlap);
    MergeOptions options;
    options.threads = 2;
    merged_ = new MergedMesh(mergePatches(*cleaned_, options));
  }
  static void TearDownTestSuite() {
    delete truth_;
    delete cleaned_;
    delete merged_;
    truth_ = cleaned_ = nullptr;
    merged_ = nullptr;
  }
  static std::vector<DepthPatch>* truth_;
  static std::vector<DepthPatch>* cleaned_;
  static MergedMesh* merged_;
};
std::vector<DepthPatch>* MergedMeshTest::truth_ = nullptr;
std::vector<DepthPatch>* MergedMeshTest::cleaned_ = nullptr;
MergedMesh* MergedMeshTest::merged_ = nullptr;

TEST_F(MergedMeshTest, HasNoTriangleOnAnotherPatchsAndOpensOnlyNarrowSeams) {
  const fs::path dir = testing::freshTestDir();
  writeMergedPly(dir / "merged.ply", *cleaned_, *merged_);
  const PlyData mesh = readPly(dir / "merged.ply");
  ASSERT_EQ(mesh.vertices.size(), merged_->vertices);
  ASSERT_EQ(mesh.faces.size(), merged_->triangles);
  std::printf(
      "merged: %zu vertices, %zu triangles (%zu across seams), %zu grid triangles dropped\n",
      merged_->vertices, merged_->triangles, merged_->seams.size(), merged_->dropped);

  // Which patch each face came from: the file holds them patch by patch.
  std::vector<std::uint32_t> face_patch;
  for (std::size_t j = 0; j < merged_->patches.size(); ++j)
    face_patch.insert(face_patch.end(), triangleCount(merged_->patches[j]), std::uint32_t(j));
  // The seam triangles come last, each a patch of its own here: one lying on a patch's triangle
  // overlaps it as much as another patch's would.
  face_patch.resize(mesh.faces.size(), std::uint32_t(merged_->patches.size()));
  const TriangleIndex index(mesh, 0.5f);

  // No overlap: a triangle's centroid on a triangle of another patch (within 0.02 mm of its
  // plane: noise-free, the patches' surfaces differ by their chord errors, micrometres). The
  // merge finds another patch's triangle where the centroid projects into that patch's grid, and
  // can miss it only where this search finds one within 0.02 mm of its plane but the projection
  // falls in a cell beside it: a few triangles in a million (13 in a run).
  std::size_t overlapping = 0;
  for (std::uint32_t t = 0; t < mesh.faces.size(); ++t) {
    const Eigen::Vector3f c = (index.vertex(t, 0) + index.vertex(t, 1) + index.vertex(t, 2)) / 3;
    bool on_another = false;
    index.holding(c, 0.02f, [&](std::uint32_t other) {
      on_another = on_another || face_patch[other] != face_patch[t];
    });
    overlapping += on_another;
  }
  std::printf("triangles whose centroid lies on another patch's: %zu of %zu\n", overlapping,
              mesh.faces.size());
  EXPECT_LT(overlapping, mesh.faces.size() / 100000);

  // Seams: the points of the truth that their own view's triangulation covers but the merged
  // mesh does not (every 4th pixel), with the seams' triangles and without. Without, a seam stays
  // open by less than a triangle of either patch: at most a few footprints wide, a strip whose
  // share of the surface grows with the pixel (1.3% of the points at full resolution, 2.8% binned
  // 2x). The stitching closes most of it; it leaves gaps where a boundary edge finds no other
  // patch's boundary vertex across, or where its triangle would overlap a kept one.
  const std::uint32_t seam_face = std::uint32_t(merged_->patches.size());
  std::size_t covered_before = 0, open = 0, open_unstitched = 0;
  double widest = 0;
  for (std::size_t j = 0; j < truth_->size(); ++j) {
    const DepthPatch& view = (*truth_)[j];
    const CellMesh own = triangulate(view);
    std::vector<std::uint8_t> in_own(view.depth().size(), 0);
    forEachTriangle(
        own, [&](const GridMesh::Triangle& t) { in_own[t[0]] = in_own[t[1]] = in_own[t[2]] = 1; });
    for (std::size_t k = 0; k < in_own.size(); k += 4) {
      if (!in_own[k]) continue;
      ++covered_before;
      const int u = int(k % std::size_t(view.width())), v = int(k / std::size_t(view.width()));
      const Eigen::Vector3f q = view.worldPoint(u, v).cast<float>();
      bool covered = false, covered_unstitched = false;
      index.holding(q, 0.02f, [&](std::uint32_t t) {
        covered = true;
        covered_unstitched = covered_unstitched || face_patch[t] != seam_face;
      });
      open_unstitched += !covered_unstitched;
      if (covered) continue;
      ++open;
      widest = std::max(widest, double(index.nearestVertex(q)));
    }
  }
  const float footprint = 450.0f / float((*truth_)[0].camera().intrinsics().fx);
  std::printf(
      "truth points in their own view's mesh but in no merged triangle: %zu of %zu (%zu without "
      "the seams' triangles), the farthest %.3f mm from a vertex (%.1f footprints)\n",
      open, covered_before, open_unstitched, widest, widest / footprint);
  EXPECT_LT(open_unstitched, covered_before / 25);
  EXPECT_LT(open, open_unstitched / 2);
  EXPECT_LT(widest, 4 * footprint);
}

TEST(MergedMeshInput, BadOptionsAndAForeignMeshAreRefusedAndTheFileStays) {
  const std::vector<DepthPatch> patches = testing::partTruthViews(2, nullptr, 0, 2);
  MergeOptions bad;
  bad.max_distance = -1;
  EXPECT_THROW(mergePatches(patches, bad), Error);
  bad = {};
  bad.threads = -2;
  EXPECT_THROW(mergePatches(patches, bad), Error);
  bad = {};
  bad.seam_reach = 0;
  EXPECT_THROW(mergePatches(patches, bad), Error);

  const MergedMesh merged = mergePatches(patches);
  const fs::path dir = testing::freshTestDir();
  writeFileAtomically(dir / "merged.ply", "old");
  const std::span<const DepthPatch> one(patches.data(), 1);
  EXPECT_THROW(writeMergedPly(dir / "merged.ply", one, merged), Error);
  MergedMesh foreign = merged;
  foreign.patches[1].codes.pop_back();
  EXPECT_THROW(writeMergedPly(dir / "merged.ply", patches, foreign), Error);
  std::vector<DepthPatch> holed = patches;
  forEachTriangle(merged.patches[0],
                  [&](const GridMesh::Triangle& t) { holed[0].depth()[t[0]] = std::nanf(""); });
  EXPECT_THROW(writeMergedPly(dir / "merged.ply", holed, merged), Error);
  ASSERT_FALSE(merged.seams.empty());
  foreign = merged;
  foreign.seams[0][2].patch = 2;
  EXPECT_THROW(writeMergedPly(dir / "merged.ply", patches, foreign), Error);
  foreign = merged;
  const DepthPatch& seam_patch = patches[foreign.seams[0][2].patch];
  std::int32_t no_point = 0;
  while (!std::isnan(seam_patch.depth()[std::size_t(no_point)])) ++no_point;
  foreign.seams[0][2].pixel = no_point;
  EXPECT_THROW(writeMergedPly(dir / "merged.ply", patches, foreign), Error);
  EXPECT_EQ(readFile(dir / "merged.ply"), "old");
  EXPECT_EQ(testing::filesIn(dir), (std::vector<std::string>{"merged.ply"}));

  writeMergedPly(dir / "merged.ply", patches, merged);
  const PlyData mesh = readPly(dir / "merged.ply");
  ASSERT_EQ(mesh.faces.size(), merged.triangles);
  // The first vertex is patch 0's first used pixel, in the world frame.
  std::size_t first = 0;
  std::vector<std::uint8_t> used(patches[0].depth().size(), 0);
  forEachTriangle(merged.patches[0],
                  [&](const GridMesh::Triangle& t) { used[t[0]] = used[t[1]] = used[t[2]] = 1; });
  while (!used[first]) ++first;
  const Eigen::Vector3f expected = patches[0]
                                       .worldPoint(int(first % std::size_t(patches[0].width())),
                                                   int(first / std::size_t(patches[0].width())))
                                       .cast<float>();
  EXPECT_LT((mesh.vertices[0] - expected).norm(), 1e-4f);
  // The seam triangles come last: the first one's corners are its pixels' points.
  const auto& face = mesh.faces[merged.triangles - merged.seams.size()];
  for (int k = 0; k < 3; ++k) {
    const MeshVertex& corner = merged.seams[0][std::size_t(k)];
    const DepthPatch& patch = patches[corner.patch];
    const Eigen::Vector3f point =
        patch.worldPoint(corner.pixel % patch.width(), corner.pixel / patch.width()).cast<float>();
    EXPECT_LT((mesh.vertices[std::size_t(face[std::size_t(k)])] - point).norm(), 1e-4f) << k;
  }
}

TEST(MergedMeshThreads, AnyCountGivesTheSameMesh) {
  std::vector<DepthPatch> patches = testing::partTruthViews(2, nullptr, 0, 2);
  removeOverlaps(patches);
  MergeOptions options;
  options.threads = 1;
  const MergedMesh one = mergePatches(patches, options);
  options.threads = 3;
  const MergedMesh three = mergePatches(patches, options);
  ASSERT_EQ(one.patches.size(), three.patches.size());
  for (std::size_t j = 0; j < one.patches.size(); ++j)
    EXPECT_TRUE(one.patches[j].codes == three.patches[j].codes) << "patch " << j;
  EXPECT_TRUE(one.seams == three.seams);
  EXPECT_EQ(one.triangles, three.triangles);
  EXPECT_GT(one.dropped, 0u);
  EXPECT_FALSE(one.seams.empty());
}

}  // namespace
}  // namespace gridscan
