// Triangulation (paper 4.1, Fig. 12) on hand-made grids, random grids and the rendered
// sphere-on-plane: the cell codes, expanded, are the reference path's triangles on every grid.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/representations.h"
#include "pipeline/geometry/triangulate.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"

namespace gridscan {
namespace {

using Triangle = GridMesh::Triangle;
using Triangles = GridMesh::Triangles;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// An undistorted camera with f = 1000 px: at depth 100 mm a row or column step may change depth by
// up to 5 * 100 / 1000 = 0.5 mm and a diagonal one by 0.71 mm under the default max_slope of 5.
std::shared_ptr<const CameraModel> smallCamera(int w, int h) {
  CameraIntrinsics c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 1000;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  return CameraModel::shared(c);
}

DepthPatch grid(int w, int h, const std::vector<float>& depth) {
  Grid<float> g(w, h);
  for (std::size_t i = 0; i < depth.size(); ++i) g[i] = depth[i];
  return DepthPatch(smallCamera(w, h), std::move(g));
}

// The triangles of `patch` from its cell codes, after checking everything the codes must agree on:
// the reference path's triangles, the streaming visitor, the count, the codes and the expansion on
// other thread counts, and codes that only a triangulation makes.
Triangles meshOf(const DepthPatch& patch, const ConnectivityOptions& options = {}) {
  const CellMesh cells = triangulate(patch, options);
  EXPECT_EQ(cells.width, patch.width());
  EXPECT_EQ(cells.height, patch.height());
  EXPECT_NO_THROW(requireValidCodes(cells, "test"));
  const GridMesh mesh = expand(cells);
  EXPECT_EQ(mesh.width, patch.width());
  EXPECT_EQ(mesh.height, patch.height());
  const GridMesh reference = triangulate<DepthPatch>(patch, options);
  EXPECT_EQ(mesh.triangles, reference.triangles);
  EXPECT_EQ(triangleCount(cells), mesh.triangles.size());
  Triangles visited;
  forEachTriangle(cells, [&](const Triangle& t) { visited.push_back(t); });
  EXPECT_EQ(visited, mesh.triangles);
  for (const int threads : {0, 2, 3, 8}) {
    CellMesh many;
    triangulate(patch, many, options, threads);
    EXPECT_EQ(many.codes, cells.codes) << threads << " threads";
    EXPECT_EQ(expand(cells, threads).triangles, mesh.triangles) << threads << " threads";
  }
  return mesh.triangles;
}

// A 3x3 patch whose top-left cell has corners a b / c d and whose third row and column are missing,
// so the other three cells (two or more corners missing) must stay empty. Pixel indices: a = 0,
// b = 1, c = 3, d = 4.
Triangles cell(float a, float b, float c, float d, const ConnectivityOptions& options = {}) {
  const DepthPatch patch = grid(3, 3, {a, b, kNaN, c, d, kNaN, kNaN, kNaN, kNaN});
  return meshOf(patch, options);
}

constexpr std::uint32_t A = 0, B = 1, C = 3, D = 4;

TEST(Triangulate, FourValidCornersSplitAlongTheDiagonalWithTheSmallerDepthDifference) {
  // |b - c| = 0.1 < |a - d| = 0.25: diagonal b-c.
  EXPECT_EQ(cell(100, 100.2f, 100.1f, 100.25f), (Triangles{{A, C, B}, {B, C, D}}));
  // |a - d| = 0.1 < |b - c| = 0.3: diagonal a-d.
  EXPECT_EQ(cell(100, 100.3f, 100, 100.1f), (Triangles{{A, D, B}, {A, C, D}}));
}

TEST(Triangulate, ATieTakesTheADiagonalAsPclDoes) {
  EXPECT_EQ(cell(100, 100, 100, 100), (Triangles{{A, D, B}, {A, C, D}}));
}

TEST(Triangulate, ACellsCodeSaysWhichTrianglesAndWhichDiagonal) {
  auto code = [](float a, float b, float c, float d) {
    return triangulate(grid(2, 2, {a, b, c, d})).codes.at(0);
  };
  EXPECT_EQ(code(100, 100, 100, 100), kFirstTriangle | kSecondTriangle | kDiagonalAD);
  EXPECT_EQ(code(100, 100.2f, 100.1f, 100.25f), kFirstTriangle | kSecondTriangle);  // b-c
  EXPECT_EQ(code(100, 100, kNaN, 100), kFirstTriangle | kDiagonalAD);               // (a, d, b)
  EXPECT_EQ(code(100, kNaN, 100, 100), kSecondTriangle | kDiagonalAD);              // (a, c, d)
  EXPECT_EQ(code(100, 100, 100, kNaN), kFirstTriangle);                             // (a, c, b)
  EXPECT_EQ(code(kNaN, 100, 100, 100), kSecondTriangle);                            // (b, c, d)
  EXPECT_EQ(code(100, 110, 100, 110), 0);  // no triangle, no diagonal bit
  EXPECT_EQ(code(kNaN, kNaN, 100, 100), 0);
}

TEST(Triangulate, OneMissingCornerLeavesTheTriangleOfTheOtherThree) {
  EXPECT_EQ(cell(kNaN, 100, 100, 100), (Triangles{{B, C, D}}));
  EXPECT_EQ(cell(100, kNaN, 100, 100), (Triangles{{A, C, D}}));
  EXPECT_EQ(cell(100, 100, kNaN, 100), (Triangles{{A, D, B}}));
  EXPECT_EQ(cell(100, 100, 100, kNaN), (Triangles{{A, C, B}}));
}

TEST(Triangulate, TwoOrMoreMissingCornersLeaveNothing) {
  for (unsigned missing = 0; missing < 16; ++missing) {
    if (std::popcount(missing) < 2) continue;
    const auto depth = [&](unsigned corner) { return missing & (1u << corner) ? kNaN : 100.0f; };
    EXPECT_TRUE(cell(depth(0), depth(1), depth(2), depth(3)).empty()) << "missing mask " << missing;
  }
}

TEST(Triangulate, AJumpOnOneSideRemovesTheTriangleOnThatSide) {
  // Each case cuts exactly one side (|difference| 0.6 > 0.5) and keeps the other five edges.
  EXPECT_EQ(cell(100, 100.6f, 100.1f, 100.3f), (Triangles{{A, C, D}}));  // a-b cut, diagonal a-d
  EXPECT_EQ(cell(100.1f, 100.3f, 100, 100.6f), (Triangles{{A, C, B}}));  // c-d cut, diagonal b-c
  EXPECT_EQ(cell(100, 100.1f, 100.6f, 100.3f), (Triangles{{A, D, B}}));  // a-c cut, diagonal a-d
  EXPECT_EQ(cell(100.1f, 100, 100.3f, 100.6f), (Triangles{{A, C, B}}));  // b-d cut, diagonal b-c
}

TEST(Triangulate, AJumpAtACornerCutsItsDiagonalAndLeavesTheOtherTriangle) {
  // The jumping corner's sides and its diagonal are cut; the other diagonal is chosen.
  EXPECT_EQ(cell(110, 100, 100, 100), (Triangles{{B, C, D}}));
  EXPECT_EQ(cell(100, 110, 100, 100), (Triangles{{A, C, D}}));
  EXPECT_EQ(cell(100, 100, 110, 100), (Triangles{{A, D, B}}));
  EXPECT_EQ(cell(100, 100, 100, 110), (Triangles{{A, C, B}}));
}

TEST(Triangulate, ADiagonalIsCutByItsOwnLongerThreshold) {
  // With d missing the triangle a c b closes on the diagonal b-c, allowed 0.71 at 100 mm: a
  // difference of 0.6 (which would cut a side) is kept, 0.9 is cut.
  EXPECT_EQ(cell(100, 100.3f, 99.7f, kNaN), (Triangles{{A, C, B}}));
  EXPECT_TRUE(cell(100, 100.45f, 99.55f, kNaN).empty());
}

TEST(Triangulate, AStepAcrossTheCellCutsBothDiagonalsAndLeavesNothing) {
  EXPECT_TRUE(cell(100, 110, 100, 110).empty());  // between the columns
  EXPECT_TRUE(cell(100, 100, 110, 110).empty());  // between the rows
}

TEST(Triangulate, TheThresholdScalesWithDepthAndIsConfigurable) {
  // Slope 4 (4 footprints of depth change per step) is kept and slope 6 is cut, at any depth.
  for (const float depth : {100.0f, 1000.0f}) {
    const float footprint = depth / 1000;
    EXPECT_EQ(cell(depth, depth + 4 * footprint, depth, depth + 4 * footprint).size(), 2u);
    EXPECT_EQ(cell(depth, depth + 6 * footprint, depth, depth + 6 * footprint).size(), 0u);
    EXPECT_EQ(cell(depth, depth + 6 * footprint, depth, depth + 6 * footprint, {10.0f}).size(), 2u);
  }
  EXPECT_THROW(cell(100, 100, 100, 100, {0.0f}), Error);
  EXPECT_THROW(cell(100, 100, 100, 100, {kNaN}), Error);
}

TEST(Triangulate, FourByFourGridsHaveTwoTrianglesPerFullCellAndOnePerCellMissingACorner) {
  const std::vector<float> flat(16, 200.0f);
  const GridMesh full{4, 4, meshOf(grid(4, 4, flat))};
  ASSERT_EQ(full.triangles.size(), 18u);
  // Row by row, cell by cell: cell (u, v) with a = 4v + u gives (a, a+5, a+1), (a, a+4, a+5).
  for (std::uint32_t v = 0, k = 0; v < 3; ++v)
    for (std::uint32_t u = 0; u < 3; ++u, k += 2) {
      const std::uint32_t a = 4 * v + u;
      EXPECT_EQ(full.triangles[k], (Triangle{a, a + 5, a + 1}));
      EXPECT_EQ(full.triangles[k + 1], (Triangle{a, a + 4, a + 5}));
    }

  std::vector<float> holed = flat;
  holed[5] = kNaN;  // pixel (1, 1), a corner of four cells
  EXPECT_EQ(meshOf(grid(4, 4, holed)).size(), 4u * 1 + 5u * 2);

  // A 2x2 block 20 mm in front: every cell that straddles it loses the triangles that cross over.
  std::vector<float> block = flat;
  for (int i : {5, 6, 9, 10}) block[std::size_t(i)] = 180.0f;
  const Triangles t = meshOf(grid(4, 4, block));
  for (const Triangle& tri : t) {
    const bool front = block[tri[0]] == 180.0f;
    EXPECT_EQ(block[tri[1]] == 180.0f, front);
    EXPECT_EQ(block[tri[2]] == 180.0f, front);
  }
  // The block's own cell, and the four corner cells that touch it in one pixel (one triangle each).
  EXPECT_EQ(t.size(), 2u + 4u);
}

TEST(Triangulate, TinyPatchesGiveEmptyMeshes) {
  EXPECT_TRUE(meshOf(grid(1, 3, {100, 100, 100})).empty());
  EXPECT_TRUE(meshOf(grid(3, 1, {100, 100, 100})).empty());
  EXPECT_TRUE(triangulate(grid(3, 1, {100, 100, 100}), {}, 4).codes.empty());
  EXPECT_TRUE(expand(triangulate(grid(1, 1, {100}))).triangles.empty());
}

TEST(Triangulate, AnyThreadCountGivesTheSameMesh) {
  // More threads than rows of cells, bands of one row, and rows whose last cells are empty (a band
  // must not write into the next band's triangles).
  std::vector<float> depth(7 * 5, 100.0f);
  for (const int i : {5, 6, 12, 13, 20, 27, 33}) depth[std::size_t(i)] = kNaN;
  const DepthPatch patch = grid(7, 5, depth);
  const CellMesh one = triangulate(patch);
  ASSERT_GT(meshOf(patch).size(), 20u);
  for (const int threads : {0, 2, 3, 4, 8}) {
    CellMesh many;
    triangulate(patch, many, {}, threads);
    EXPECT_EQ(many.codes, one.codes) << threads << " threads";
    GridMesh expanded;
    expand(one, expanded, threads);
    EXPECT_EQ(expanded.triangles, expand(one).triangles) << threads << " threads";
  }
  EXPECT_THROW(triangulate(patch, {}, -1), Error);
  EXPECT_THROW(expand(one, -1), Error);
}

// Random grids, each made to hit one of the rule's cases often: depths on a coarse ladder (exact
// ties of the two diagonals), steps near the cut and far over it, holes, and tiny shapes.
TEST(Triangulate, RandomGridsExpandToTheReferenceTriangles) {
  std::mt19937 random(18);
  const std::pair<int, int> sizes[] = {{1, 1}, {1, 9}, {9, 1},  {2, 2},   {2, 7},
                                       {7, 2}, {3, 3}, {17, 9}, {33, 16}, {64, 31}};
  std::size_t triangles = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const auto [w, h] = sizes[std::size_t(trial) % std::size(sizes)];
    const int kind = trial / int(std::size(sizes)) % 4;
    std::uniform_real_distribution<float> unit(0, 1);
    std::vector<float> depth(std::size_t(w) * std::size_t(h));
    for (float& d : depth) {
      const float r = unit(random);
      if (kind == 0)  // a ladder of 0.25 mm steps: ties, and differences at the cut (0.5, 0.71)
        d = 100 + 0.25f * float(int(r * 4));
      else if (kind == 1)  // smooth noise around the cut
        d = 100 + 0.7f * r;
      else if (kind == 2)  // a ladder with jumps
        d = r < 0.2f ? 150.0f : 100 + 0.25f * float(int(r * 3));
      else  // holes and ties
        d = r < 0.3f ? kNaN : r < 0.6f ? 200.0f : 200.5f;
    }
    const Triangles t = meshOf(grid(w, h, depth));
    triangles += t.size();
    if (::testing::Test::HasFailure()) FAIL() << "trial " << trial << ", " << w << "x" << h;
  }
  EXPECT_GT(triangles, 10'000u);
}

TEST(CellMesh, InvalidCodesThrow) {
  CellMesh mesh = triangulate(grid(3, 3, std::vector<float>(9, 100.0f)));
  EXPECT_NO_THROW(requireValidCodes(mesh, "test"));
  mesh.codes[3] = kDiagonalAD;  // a diagonal without a triangle
  EXPECT_THROW(expand(mesh), Error);
  mesh.codes[3] = 8;
  EXPECT_THROW(expand(mesh), Error);
  mesh.codes[3] = 0;
  mesh.codes.pop_back();
  EXPECT_THROW(expand(mesh), Error);
  EXPECT_THROW(expand(CellMesh{1, 4, CellMesh::Codes(3, 0)}), Error);
  EXPECT_TRUE(expand(CellMesh{1, 4, {}}).triangles.empty());
}

class TriangulateScene : public ::testing::Test {
 protected:
  std::shared_ptr<const CameraModel> camera = CameraModel::shared(sim::defaultCameraIntrinsics());
  DepthPatch patch = sim::renderDepth(sim::SphereOnPlane{}, camera);
};

TEST_F(TriangulateScene, EveryTriangleFacesTheCameraAndUsesValidPixels) {
  const GridMesh mesh = expand(triangulate(patch));
  ASSERT_GT(mesh.triangles.size(), 1'500'000u);
  std::size_t away = 0;
  for (const Triangle& tri : mesh.triangles) {
    Eigen::Vector3d p[3];
    for (int k = 0; k < 3; ++k) {
      const int u = int(tri[k] % 1280), v = int(tri[k] / 1280);
      ASSERT_TRUE(patch.valid(u, v));
      p[k] = patch.point(u, v).cast<double>();
    }
    away += (p[1] - p[0]).cross(p[2] - p[0]).dot(p[0]) >= 0;
  }
  EXPECT_EQ(away, 0u);
}

TEST_F(TriangulateScene, NoTriangleJoinsTheSphereToThePlane) {
  const sim::SphereOnPlane scene;
  const GridMesh mesh = expand(triangulate(patch));
  for (const Triangle& tri : mesh.triangles) {
    int on_plane = 0;
    for (const std::uint32_t i : tri) on_plane += patch.depth()[i] == float(scene.plane_z);
    ASSERT_TRUE(on_plane == 0 || on_plane == 3);
  }
}

TEST_F(TriangulateScene, TheCodesExpandToTheReferenceMeshOnEveryRepresentation) {
  const CellMesh cells = triangulate(patch);
  EXPECT_EQ(cells.codes.size(), 1279u * 1023u);
  const GridMesh fast = expand(cells);
  CellMesh reused;
  reused.width = 3;
  reused.codes.assign(7, 1);
  triangulate(patch, reused);
  EXPECT_EQ(reused.codes, cells.codes);
  GridMesh expanded;
  expanded.triangles.assign(7, Triangle{1, 2, 3});
  for (const int threads : {1, 2, 3}) {
    triangulate(patch, reused, {}, threads);
    EXPECT_EQ(reused.codes, cells.codes) << threads << " threads";
    expand(cells, expanded, threads);
    EXPECT_EQ(expanded.triangles, fast.triangles) << threads << " threads";
  }
  EXPECT_EQ(triangleCount(cells), fast.triangles.size());
  std::size_t k = 0, differ = 0;
  forEachTriangle(cells, [&](const Triangle& t) { differ += t != fast.triangles[k++]; });
  EXPECT_EQ(k, fast.triangles.size());
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(triangulate<DepthPatch>(patch).triangles, fast.triangles);
  EXPECT_EQ(triangulate(PointArray(patch)).triangles, fast.triangles);
  EXPECT_EQ(triangulate(PointerArray(patch)).triangles, fast.triangles);
  EXPECT_EQ(triangulate(DepthArray(patch)).triangles, fast.triangles);
}

}  // namespace
}  // namespace gridscan
