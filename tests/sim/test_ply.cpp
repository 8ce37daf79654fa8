#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "pipeline/core/error.h"
#include "sim/scene/triangle_mesh.h"

namespace gridscan::sim {
namespace {

const std::string kAsciiQuad =
    "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\nproperty float x\n"
    "property float y\nproperty float z\nproperty uchar red\nelement face 1\n"
    "property list uchar int vertex_indices\nend_header\n"
    "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 9\n4 0 1 2 3\n";

std::string binaryQuad() {
  std::string out =
      "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 4\r\nproperty double x\r\n"
      "property double y\r\nproperty double z\r\nelement face 2\r\n"
      "property list uchar uint vertex_index\r\nproperty float quality\r\nend_header\r\n";
  auto put = [&](auto value) { out.append(reinterpret_cast<const char*>(&value), sizeof value); };
  for (const double v : {0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.}) put(v);
  put(std::uint8_t(3)), put(0u), put(1u), put(2u), put(0.5f);
  put(std::uint8_t(3)), put(0u), put(2u), put(3u), put(0.5f);
  return out;
}

std::string plyError(const std::string& bytes) {
  try {
    parsePly(bytes, "mesh.ply");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Ply, AsciiPolygonsAreFanTriangulated) {
  const TriangleMesh mesh = parsePly(kAsciiQuad, "quad");
  ASSERT_EQ(mesh.vertices.size(), 4u);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.vertices[2], Eigen::Vector3f(1, 1, 0));
  EXPECT_EQ(mesh.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}

TEST(Ply, BinaryLittleEndianWithDoublesAndExtraProperties) {
  const TriangleMesh mesh = parsePly(binaryQuad(), "quad");
  ASSERT_EQ(mesh.vertices.size(), 4u);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.vertices[3], Eigen::Vector3f(0, 1, 0));
  EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}

TEST(Ply, LoadsFromAFile) {
  const auto dir = std::filesystem::path(GRIDSCAN_TEST_TMP) / "ply";
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "quad.ply", std::ios::binary) << binaryQuad(); }
  EXPECT_EQ(loadPly(dir / "quad.ply").triangles.size(), 2u);
  try {
    loadPly(dir / "missing.ply");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.ply: cannot open the mesh file"),
              std::string::npos);
  }
}

TEST(Ply, BadFilesAreRejectedWithTheReason) {
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    return s.replace(s.find(from), from.size(), to);
  };
  struct Case {
    std::string bytes;
    const char* expect;
  };
  const std::string bin = binaryQuad();
  for (const Case& c : {
           Case{"solid cube\n", "mesh.ply: not a PLY file"},
           Case{replace(kAsciiQuad, "ascii", "binary_big_endian"),
                "format \"binary_big_endian\" is not supported"},
           Case{replace(kAsciiQuad, "1.0", "2.0"), "PLY version \"2.0\" is not supported"},
           Case{kAsciiQuad.substr(0, kAsciiQuad.find("end_header")),
                "the header has no end_header line"},
           Case{replace(kAsciiQuad, "property float y\n", ""), "lacks an x, y or z property"},
           Case{replace(kAsciiQuad, "float x", "quad x"), "unknown property type \"quad\""},
           Case{replace(kAsciiQuad, "4 0 1 2 3", "4 0 1 2 7"), "a face refers to vertex 7 of 4"},
           Case{replace(kAsciiQuad, "4 0 1 2 3", "2 0 1"), "face 0 has 2 vertices"},
           Case{replace(kAsciiQuad, "1 1 0 0", "1 x 0 0"), "bad number \"x\" in vertex 2"},
           Case{replace(kAsciiQuad, "4 0 1 2 3\n", ""), "the data ends inside face 0"},
           Case{kAsciiQuad + "5\n", "unexpected data after the last element"},
           Case{replace(replace(kAsciiQuad, "element face 1", "element face 0"), "4 0 1 2 3\n", ""),
                "the mesh has no faces"},
           Case{replace(kAsciiQuad, "vertex_indices", "corners"), "no vertex_indices list"},
           Case{bin.substr(0, bin.size() - 3), "the data ends inside face 1"},
           Case{bin + "x", "unexpected data after the last element"},
       }) {
    const std::string message = plyError(c.bytes);
    EXPECT_EQ(message.rfind("mesh.ply: ", 0), 0u) << message;
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.expect << " -> " << message;
  }
}

}  // namespace
}  // namespace gridscan::sim
