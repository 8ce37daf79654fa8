// Mesh scenes from PLY: loadPly reads through readPly (tests/pipeline/test_ply_read.cpp tests the
// parser) and adds the mesh's own rules.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/io/ply_read.h"
#include "sim/scene/triangle_mesh.h"
#include "tests/support/test_dir.h"

namespace gridscan::sim {
namespace {

namespace fs = std::filesystem;

const std::string kAsciiQuad =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

std::string meshError(const std::string& bytes) {
  try {
    meshFromPly(parsePly(bytes, "mesh.ply"), "mesh.ply");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Ply, LoadsAMeshFromAFile) {
  const fs::path dir = testing::freshTestDir();
  { std::ofstream(dir / "quad.ply", std::ios::binary) << kAsciiQuad; }
  const TriangleMesh mesh = loadPly(dir / "quad.ply");
  ASSERT_EQ(mesh.vertices.size(), 4u);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(1, 1, 0));
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}

TEST(Ply, ErrorsNameTheFile) {
  const fs::path dir = testing::freshTestDir();
  const auto loadError = [](const fs::path& path) {
    try {
      loadPly(path);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(
      loadError(dir / "missing.ply").rfind((dir / "missing.ply").string() + ": cannot open", 0),
      0u);
  { std::ofstream(dir / "broken.ply", std::ios::binary) << kAsciiQuad.substr(0, 100); }
  EXPECT_EQ(loadError(dir / "broken.ply").rfind((dir / "broken.ply").string() + ": ", 0), 0u);
  {
    std::ofstream(dir / "points.ply", std::ios::binary)
        << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
           "property float z\nend_header\n0 0 0\n";
  }
  EXPECT_EQ(loadError(dir / "points.ply"),
            (dir / "points.ply").string() + ": the mesh has no faces");
}

TEST(Ply, AMeshNeedsFacesAndFiniteVertices) {
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    return s.replace(s.find(from), from.size(), to);
  };
  EXPECT_EQ(meshError(kAsciiQuad), "");
  EXPECT_EQ(meshError(replace(replace(kAsciiQuad, "element face 1", "element face 0"),
                              "4 0 1 2 3\n", "")),
            "mesh.ply: the mesh has no faces");
  for (const char* bad : {"nan", "inf", "-inf", "1e39"})
    EXPECT_EQ(meshError(replace(kAsciiQuad, "1 1 0", std::string("1 ") + bad + " 0")),
              "mesh.ply: vertex 2 has a coordinate that is not finite")
        << bad;
}

}  // namespace
}  // namespace gridscan::sim
