// PLY exports: points and meshes written from patches and general meshes, read back by readPly
// (whose own tests are test_ply_read.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/geometry/normals.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/ply_export.h"
#include "pipeline/io/ply_read.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

namespace fs = std::filesystem;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// 16x12, depth 300 + u + 10 v, no point where (u + v) % 5 == 0.
DepthPatch smallPatch() {
  DepthPatch patch(CameraModel::shared(CameraIntrinsics{16, 12, 20, 20, 7.5, 5.5, {}}));
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u)
      patch.depth()(u, v) = (u + v) % 5 == 0 ? kNaN : float(300 + u + 10 * v);
  return patch;
}

// Rendered once per binary run: the ray table and the render dominate a sanitizer build's time.
const DepthPatch& spherePatch() {
  static const DepthPatch patch =
      sim::renderDepth(sim::SphereOnPlane{}, CameraModel::shared(sim::defaultCameraIntrinsics()));
  return patch;
}

std::uint32_t pixel(const DepthPatch& patch, int u, int v) {
  return std::uint32_t(v * patch.width() + u);
}

TEST(PlyPoints, RoundTripEqualsPatchPoints) {
  const DepthPatch& patch = spherePatch();
  const fs::path path = testing::freshTestDir() / "points.ply";
  writePlyPoints(path, patch);

  const PlyData ply = readPly(path);
  ASSERT_EQ(ply.vertices.size(), patch.validCount());
  EXPECT_TRUE(ply.normals.empty());
  EXPECT_TRUE(ply.intensity.empty());
  EXPECT_TRUE(ply.faces.empty());
  std::size_t i = 0;
  float worst = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u)
      if (patch.valid(u, v))
        worst = std::max(worst, (ply.vertices[i++] - patch.point(u, v)).norm());
  // The floats are copied, so the round trip is exact; float eps is the brief's bound.
  EXPECT_LE(worst, 450 * std::numeric_limits<float>::epsilon());
  EXPECT_EQ(testing::filesIn(path.parent_path()), std::vector<std::string>{"points.ply"});
}

TEST(PlyPoints, WorldFrameCarriesNormalsAndTexture) {
  DepthPatch patch = smallPatch();
  const Pose pose = Pose::fromAxisAngle({0.2, -0.1, 0.3}, {100, -50, 20});
  patch.setPose(pose);
  Grid<float> texture(patch.width(), patch.height());
  NormalMap normals{Grid<float>(patch.width(), patch.height()),
                    Grid<float>(patch.width(), patch.height()),
                    Grid<float>(patch.width(), patch.height())};
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      texture(u, v) = float(u * 100 + v);
      const Eigen::Vector3f n =
          u == 3 ? Eigen::Vector3f(kNaN, kNaN, kNaN)
                 : Eigen::Vector3f(0.1f * float(u), -0.05f * float(v), -1).normalized();
      normals.x(u, v) = n.x();
      normals.y(u, v) = n.y();
      normals.z(u, v) = n.z();
    }
  patch.setTexture(texture);
  const fs::path path = testing::freshTestDir() / "world.ply";
  writePlyPoints(path, patch, {.world_frame = true, .normals = &normals});

  const PlyData ply = readPly(path);
  ASSERT_EQ(ply.vertices.size(), patch.validCount());
  ASSERT_EQ(ply.normals.size(), patch.validCount());
  ASSERT_EQ(ply.intensity.size(), patch.validCount());
  std::size_t i = 0;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      if (!patch.valid(u, v)) continue;
      const Eigen::Vector3f world = patch.worldPoint(u, v).cast<float>();
      EXPECT_LE((ply.vertices[i] - world).norm(), 1e-4f);
      const Eigen::Vector3f rotated = pose.rotation.cast<float>() * normals(u, v);
      for (int k = 0; k < 3; ++k) {
        if (u == 3)
          EXPECT_TRUE(std::isnan(ply.normals[i][k]));
        else
          EXPECT_NEAR(ply.normals[i][k], rotated[k], 1e-6f);
      }
      EXPECT_EQ(ply.intensity[i], texture(u, v));
      ++i;
    }

  writePlyPoints(path, patch, {.texture = false});
  EXPECT_TRUE(readPly(path).intensity.empty());
}

TEST(PlyPoints, NormalsOfAnotherSizeThrow) {
  const DepthPatch patch = smallPatch();
  const NormalMap normals{Grid<float>(8, 6), Grid<float>(8, 6), Grid<float>(8, 6)};
  const fs::path dir = testing::freshTestDir();
  EXPECT_THROW(writePlyPoints(dir / "n.ply", patch, {.normals = &normals}), Error);
  EXPECT_TRUE(testing::filesIn(dir).empty());
}

TEST(PlyMesh, GridMeshBecomesTheUsedPixelsOnly) {
  const DepthPatch patch = smallPatch();
  GridMesh mesh{patch.width(), patch.height(), {}};
  // Out of pixel order on purpose; pixel (2, 1) is shared; (1, 1) is valid but unused.
  mesh.triangles.push_back({pixel(patch, 7, 5), pixel(patch, 8, 5), pixel(patch, 7, 6)});
  mesh.triangles.push_back({pixel(patch, 2, 1), pixel(patch, 3, 1), pixel(patch, 2, 2)});
  mesh.triangles.push_back({pixel(patch, 3, 1), pixel(patch, 4, 2), pixel(patch, 2, 2)});
  const fs::path path = testing::freshTestDir() / "mesh.ply";
  writePlyMesh(path, patch, mesh);

  const PlyData ply = readPly(path);
  std::set<std::uint32_t> used;
  for (const auto& t : mesh.triangles) used.insert(t.begin(), t.end());
  ASSERT_EQ(ply.vertices.size(), used.size());
  // Vertices come in ascending pixel order.
  std::size_t i = 0;
  for (const std::uint32_t p : used) {
    EXPECT_EQ(ply.vertices[i], patch.point(int(p % 16), int(p / 16))) << "pixel " << p;
    ++i;
  }
  ASSERT_EQ(ply.faces.size(), mesh.triangles.size());
  for (std::size_t t = 0; t < ply.faces.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t p = mesh.triangles[t][k];
      EXPECT_EQ(ply.vertices[ply.faces[t][k]], patch.point(int(p % 16), int(p / 16)));
    }
  // Used pixels 18 19 34 36 87 88 103 become vertices 0..6.
  EXPECT_EQ(ply.faces[0], (std::array<std::uint32_t, 3>{4, 5, 6}));
  EXPECT_EQ(ply.faces[2], (std::array<std::uint32_t, 3>{1, 3, 2}));
}

TEST(PlyMesh, SphereMeshRoundTrips) {
  const DepthPatch& patch = spherePatch();
  // Two triangles per 2x2 block of valid pixels, every other block.
  GridMesh mesh{patch.width(), patch.height(), {}};
  for (int v = 0; v + 1 < patch.height(); v += 2)
    for (int u = 0; u + 1 < patch.width(); u += 2)
      if (patch.valid(u, v) && patch.valid(u + 1, v) && patch.valid(u, v + 1) &&
          patch.valid(u + 1, v + 1)) {
        mesh.triangles.push_back(
            {pixel(patch, u, v), pixel(patch, u, v + 1), pixel(patch, u + 1, v)});
        mesh.triangles.push_back(
            {pixel(patch, u + 1, v), pixel(patch, u, v + 1), pixel(patch, u + 1, v + 1)});
      }
  const fs::path path = testing::freshTestDir() / "sphere.ply";
  writePlyMesh(path, patch, mesh);
  const PlyData ply = readPly(path);
  ASSERT_EQ(ply.faces.size(), mesh.triangles.size());
  EXPECT_EQ(ply.vertices.size(), 2 * mesh.triangles.size());
  for (std::size_t t = 0; t < ply.faces.size(); t += 997)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t p = mesh.triangles[t][k];
      EXPECT_EQ(ply.vertices[ply.faces[t][k]], patch.point(int(p % 1280), int(p / 1280)));
    }
}

TEST(PlyMesh, BadTrianglesThrowAndLeaveTheOldFile) {
  const DepthPatch patch = smallPatch();
  const fs::path dir = testing::freshTestDir();
  const fs::path path = dir / "mesh.ply";
  GridMesh mesh{patch.width(),
                patch.height(),
                {{pixel(patch, 1, 1), pixel(patch, 2, 1), pixel(patch, 1, 2)}}};
  writePlyMesh(path, patch, mesh);
  const auto size = fs::file_size(path);

  GridMesh nan_pixel = mesh;
  nan_pixel.triangles.push_back({pixel(patch, 1, 1), pixel(patch, 2, 3), pixel(patch, 1, 2)});
  try {
    writePlyMesh(path, patch, nan_pixel);
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("triangle 1 refers to pixel (2, 3), which has no point"),
              std::string::npos)
        << e.what();
  }
  GridMesh out_of_range = mesh;
  out_of_range.triangles[0][2] = 16 * 12;
  EXPECT_THROW(writePlyMesh(path, patch, out_of_range), Error);
  GridMesh other_size = mesh;
  other_size.width = 12;
  EXPECT_THROW(writePlyMesh(path, patch, other_size), Error);

  EXPECT_EQ(fs::file_size(path), size);
  EXPECT_EQ(testing::filesIn(dir), std::vector<std::string>{"mesh.ply"});
  EXPECT_THROW(writePlyMesh(dir / "missing" / "mesh.ply", patch, mesh), Error);
}

TEST(PlyMesh, GeneralMeshRoundTrips) {
  const std::vector<Eigen::Vector3f> vertices{
      {0, 0, 400}, {10, 0, 400}, {0, 10, 401}, {10, 10, 402}};
  const std::vector<std::array<std::uint32_t, 3>> faces{{0, 2, 1}, {1, 2, 3}};
  const std::vector<Eigen::Vector3f> normals{
      {0, 0, -1}, {0, 0.6f, -0.8f}, {0, 0, -1}, {0.6f, 0, -0.8f}};
  const fs::path dir = testing::freshTestDir();
  writePlyMesh(dir / "general.ply", vertices, faces, normals);
  const PlyData ply = readPly(dir / "general.ply");
  EXPECT_EQ(ply.vertices, vertices);
  EXPECT_EQ(ply.normals, normals);
  EXPECT_EQ(ply.faces, faces);
  EXPECT_TRUE(ply.intensity.empty());

  writePlyMesh(dir / "plain.ply", vertices, faces);
  EXPECT_TRUE(readPly(dir / "plain.ply").normals.empty());

  const std::vector<std::array<std::uint32_t, 3>> out_of_range{{0, 1, 4}};
  EXPECT_THROW(writePlyMesh(dir / "bad.ply", vertices, out_of_range), Error);
  EXPECT_THROW(writePlyMesh(dir / "bad.ply", vertices, faces, std::span(normals).first(3)), Error);
  std::vector<Eigen::Vector3f> with_nan = vertices;
  with_nan[3].y() = kNaN;
  EXPECT_THROW(writePlyMesh(dir / "bad.ply", with_nan, faces), Error);
  EXPECT_FALSE(fs::exists(dir / "bad.ply"));
}

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The mesh streamed from cell codes is the file of the index mesh: the codes' expansion and the
// reference triangulation's, byte for byte, with every vertex option.
TEST(PlyMesh, CellCodesWriteTheFileOfTheirIndexMesh) {
  DepthPatch patch = spherePatch();
  patch.setPose(Pose::fromAxisAngle({0, 0.3, 0}, {1, 2, 3}));
  Grid<float> texture(patch.width(), patch.height());
  for (std::size_t i = 0; i < texture.size(); ++i) texture[i] = float(i % 251);
  patch.setTexture(std::move(texture));
  const NormalMap normals = pointNormals(patch);
  const CellMesh cells = triangulate(patch);
  const GridMesh reference = triangulate<DepthPatch>(patch);
  ASSERT_EQ(expand(cells).triangles, reference.triangles);
  const fs::path dir = testing::freshTestDir();
  const PlyPointOptions options[] = {
      {}, {.world_frame = true, .normals = &normals}, {.normals = &normals, .texture = false}};
  for (const PlyPointOptions& o : options) {
    writePlyMesh(dir / "codes.ply", patch, cells, o);
    writePlyMesh(dir / "index.ply", patch, reference, o);
    const std::string codes = readBytes(dir / "codes.ply");
    ASSERT_GT(codes.size(), 20'000'000u);
    EXPECT_TRUE(codes == readBytes(dir / "index.ply"));
  }
  EXPECT_EQ(readPly(dir / "codes.ply").faces.size(), reference.triangles.size());
}

TEST(PlyMesh, CellCodesOfRandomGridsWriteTheFileOfTheirIndexMesh) {
  std::mt19937 random(18);
  std::uniform_real_distribution<float> unit(0, 1);
  const fs::path dir = testing::freshTestDir();
  const std::pair<int, int> sizes[] = {{1, 5}, {2, 2}, {3, 7}, {16, 12}, {31, 17}};
  for (const auto& [w, h] : sizes)
    for (int trial = 0; trial < 5; ++trial) {
      DepthPatch patch(CameraModel::shared(
          CameraIntrinsics{w, h, 1000, 1000, 0.5 * (w - 1), 0.5 * (h - 1), {}}));
      // At 300 mm a side may step 1.5 mm: steps of 1 mm, ties, jumps to 330 and holes.
      for (std::size_t i = 0; i < patch.depth().size(); ++i) {
        const float r = unit(random);
        patch.depth()[i] = r < 0.25f ? kNaN : r < 0.35f ? 330.0f : 300 + float(int(r * 8));
      }
      const CellMesh cells = triangulate(patch);
      writePlyMesh(dir / "codes.ply", patch, cells);
      writePlyMesh(dir / "index.ply", patch, triangulate<DepthPatch>(patch));
      EXPECT_TRUE(readBytes(dir / "codes.ply") == readBytes(dir / "index.ply"))
          << w << "x" << h << " trial " << trial;
    }
}

TEST(PlyMesh, InvalidCellCodesThrowAndWriteNothing) {
  const DepthPatch patch = smallPatch();
  const fs::path dir = testing::freshTestDir();
  CellMesh cells = triangulate(patch);
  cells.codes[7] = 12;
  EXPECT_THROW(writePlyMesh(dir / "bad.ply", patch, cells), Error);
  cells.codes.pop_back();
  EXPECT_THROW(writePlyMesh(dir / "bad.ply", patch, cells), Error);
  CellMesh over_a_hole = triangulate(patch);
  over_a_hole.codes[0] = kFirstTriangle;  // pixel (0, 0) has no point
  EXPECT_THROW(writePlyMesh(dir / "bad.ply", patch, over_a_hole), Error);
  EXPECT_THROW(writePlyMesh(dir / "bad.ply", smallPatch(), triangulate(spherePatch())), Error);
  EXPECT_TRUE(testing::filesIn(dir).empty());
}

TEST(PlyMesh, TruncatedOrPaddedExportsDoNotRead) {
  const DepthPatch patch = smallPatch();
  GridMesh mesh{patch.width(),
                patch.height(),
                {{pixel(patch, 1, 1), pixel(patch, 2, 1), pixel(patch, 1, 2)},
                 {pixel(patch, 2, 1), pixel(patch, 2, 2), pixel(patch, 1, 2)}}};
  const fs::path dir = testing::freshTestDir();
  writePlyMesh(dir / "mesh.ply", patch, mesh);
  const std::string bytes = readBytes(dir / "mesh.ply");
  ASSERT_NO_THROW(readPly(dir / "mesh.ply"));
  // Cut inside the header, the vertices and the faces; then one byte too many.
  for (const std::size_t keep : {std::size_t(10), bytes.size() - 2 * 13 - 5, bytes.size() - 1}) {
    writeBytes(dir / "cut.ply", bytes.substr(0, keep));
    EXPECT_THROW(readPly(dir / "cut.ply"), Error) << "kept " << keep;
  }
  writeBytes(dir / "long.ply", bytes + "x");
  EXPECT_THROW(readPly(dir / "long.ply"), Error);
}

}  // namespace
}  // namespace gridscan
