// The PLY reader: ascii and binary little-endian, any scalar type, polygons fanned into triangles,
// other properties and elements skipped, and a clear error (never a crash) for broken or hostile
// files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/ply_read.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan {
namespace {

using Triangle = std::array<std::uint32_t, 3>;
using testing::errorOf;

const std::string kAsciiQuad =
    "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\nproperty float x\n"
    "property float y\nproperty float z\nproperty uchar red\nelement face 1\n"
    "property list uchar int vertex_indices\nend_header\n"
    "0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0 9\n4 0 1 2 3\n";

template <typename T>
void put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

// Doubles, CRLF header lines, a face property after the index list.
std::string binaryQuad() {
  std::string out =
      "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 4\r\nproperty double x\r\n"
      "property double y\r\nproperty double z\r\nelement face 2\r\n"
      "property list uchar uint vertex_index\r\nproperty float quality\r\nend_header\r\n";
  for (const double v : {0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.}) put(out, v);
  put(out, std::uint8_t(3)), put(out, 0u), put(out, 1u), put(out, 2u), put(out, 0.5f);
  put(out, std::uint8_t(3)), put(out, 0u), put(out, 2u), put(out, 3u), put(out, 0.5f);
  return out;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

std::string plyError(const std::string& bytes) {
  return errorOf([&] { parsePly(bytes, "mesh.ply"); });
}

TEST(PlyRead, AsciiPolygonsAreFanTriangulated) {
  const PlyData ply = parsePly(kAsciiQuad, "quad");
  ASSERT_EQ(ply.vertices.size(), 4u);
  EXPECT_EQ(ply.vertices[2], Eigen::Vector3f(1, 1, 0));
  EXPECT_TRUE(ply.normals.empty());
  EXPECT_TRUE(ply.intensity.empty());
  EXPECT_EQ(ply.faces, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));

  const PlyData hexagon =
      parsePly(replaced(replaced(kAsciiQuad, "vertex 4", "vertex 6"), "0 1 0 9\n4 0 1 2 3\n",
                        "0 1 0 9\n2 2 0 0\n2 3 0 0\n"
                        "6 5 4 3 2 1 0\n"),
               "hexagon");
  EXPECT_EQ(hexagon.faces, (std::vector<Triangle>{{5, 4, 3}, {5, 3, 2}, {5, 2, 1}, {5, 1, 0}}));
}

TEST(PlyRead, BinaryLittleEndianWithDoublesAndExtraProperties) {
  const PlyData ply = parsePly(binaryQuad(), "quad");
  ASSERT_EQ(ply.vertices.size(), 4u);
  EXPECT_EQ(ply.vertices[3], Eigen::Vector3f(0, 1, 0));
  EXPECT_EQ(ply.faces, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}}));
}

TEST(PlyRead, EveryScalarTypeReads) {
  // One vertex per run, x y z of the type under test, a value each type holds exactly.
  for (const char* type :
       {"char", "int8", "uchar", "uint8", "short", "int16", "ushort", "uint16", "int", "int32",
        "uint", "uint32", "float", "float32", "double", "float64"}) {
    const std::string header = std::string("ply\nformat ascii 1.0\nelement vertex 1\n") +
                               "property " + type + " x\nproperty " + type + " y\nproperty " +
                               type + " z\nend_header\n";
    const PlyData ply = parsePly(header + "1 2 127\n", type);
    ASSERT_EQ(ply.vertices.size(), 1u) << type;
    EXPECT_EQ(ply.vertices[0], Eigen::Vector3f(1, 2, 127)) << type;
    EXPECT_TRUE(ply.faces.empty());
  }
  std::string bin =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty char a\n"
      "property ushort x\nproperty int y\nproperty float z\nproperty short b\n"
      "property uint c\nproperty double d\nproperty int8 e\nend_header\n";
  put(bin, std::int8_t(-1)), put(bin, std::uint16_t(65535)), put(bin, std::int32_t(-70000));
  put(bin, 0.25f), put(bin, std::int16_t(-2)), put(bin, 7u), put(bin, 1.5), put(bin, 'x');
  EXPECT_EQ(parsePly(bin, "mixed").vertices.at(0), Eigen::Vector3f(65535, -70000, 0.25f));
}

TEST(PlyRead, NormalsIntensityAndSkippedProperties) {
  // A list property in the vertex element and a whole element with lists, both skipped; nx ny
  // nz and intensity in any order among the rest.
  const std::string ply_text =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float intensity\nproperty float x\n"
      "property list uchar float tags\nproperty float nz\nproperty float y\nproperty float ny\n"
      "property float z\nproperty float nx\nelement edge 1\nproperty list int int ends\n"
      "property uchar strength\nelement face 1\nproperty list uchar float texcoord\n"
      "property list ushort short vertex_indices\nend_header\n"
      "5 1 2 9 9 1 2 0 3 0\n"
      "6 4 0 nan 5 0 6 -inf\n"
      "2 0 1 200\n"
      "6 0 0 1 0 1 1 3 0 1 0\n";
  const PlyData ply = parsePly(ply_text, "mixed");
  ASSERT_EQ(ply.vertices.size(), 2u);
  EXPECT_EQ(ply.vertices[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(ply.vertices[1], Eigen::Vector3f(4, 5, 6));
  ASSERT_EQ(ply.normals.size(), 2u);
  EXPECT_EQ(ply.normals[0], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(ply.normals[1].x(), -std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(ply.normals[1].z())) << "the reader passes NaN on";
  EXPECT_EQ(ply.intensity, (std::vector<float>{5, 6}));
  EXPECT_EQ(ply.faces, (std::vector<Triangle>{{0, 1, 0}}));

  // Only some of nx ny nz: no normals.
  const PlyData partial =
      parsePly(replaced(ply_text, "property float ny\n", "property float m\n"), "partial");
  EXPECT_TRUE(partial.normals.empty());
  EXPECT_EQ(partial.vertices.size(), 2u);
}

TEST(PlyRead, BadFilesAreRejectedWithTheReason) {
  struct Case {
    std::string bytes;
    const char* expect;
  };
  const std::string bin = binaryQuad();
  for (const Case& c : {
           Case{"", "not a PLY file"},
           Case{"solid cube\n", "not a PLY file"},
           Case{"ply", "not a PLY file"},
           Case{replaced(kAsciiQuad, "ascii", "binary_big_endian"),
                "format \"binary_big_endian\" is not supported"},
           Case{replaced(kAsciiQuad, "1.0", "2.0"), "PLY version \"2.0\" is not supported"},
           Case{replaced(kAsciiQuad, "format ascii 1.0\n", ""), "the header has no format line"},
           Case{replaced(kAsciiQuad, "format ascii 1.0\n", "format ascii 1.0\nformat ascii 1.0\n"),
                "bad header line \"format ascii 1.0\""},
           Case{kAsciiQuad.substr(0, kAsciiQuad.find("end_header")),
                "the header has no end_header line"},
           Case{replaced(kAsciiQuad, "comment", "remark"), "unknown header line \"remark"},
           Case{replaced(kAsciiQuad, "element vertex 4", "element vertex four"),
                "element count \"four\" is not a number"},
           Case{replaced(kAsciiQuad, "element vertex 4", "element vertex -4"),
                "element count \"-4\" is not a number"},
           Case{replaced(kAsciiQuad, "element vertex 4", "element vertex 99999999999999999999"),
                "element count \"99999999999999999999\" is not a number"},
           Case{replaced(kAsciiQuad, "element face 1", "element vertex 1"),
                "element \"vertex\" appears twice"},
           Case{replaced(kAsciiQuad, "property uchar red", "property uchar x"),
                "property \"x\" appears twice in element \"vertex\""},
           Case{replaced(kAsciiQuad, "element vertex 4\n", "property float w\nelement vertex 4\n"),
                "a property comes before any element"},
           Case{replaced(kAsciiQuad, "float x", "quad x"), "unknown property type \"quad\""},
           Case{replaced(kAsciiQuad, "uchar int vertex_indices", "uchar half vertex_indices"),
                "unknown property type \"half\""},
           Case{replaced(kAsciiQuad, "uchar int vertex_indices", "float int vertex_indices"),
                "a list length type must be an integer type"},
           Case{replaced(kAsciiQuad, "property float x", "property float x extra"),
                "bad property line"},
           Case{replaced(kAsciiQuad, "element vertex", "element point"),
                "the header declares no vertex element"},
           Case{replaced(kAsciiQuad, "property float y\n", ""), "lacks an x, y or z property"},
           Case{replaced(kAsciiQuad, "property float y", "property list uchar float y"),
                "lacks an x, y or z property"},
           Case{replaced(kAsciiQuad, "vertex_indices", "corners"), "no vertex_indices list"},
           Case{replaced(kAsciiQuad, "uchar int vertex_indices", "uchar float vertex_indices"),
                "vertex_indices must be of an integer type"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3", "4 0 1 2 7"), "face 0 refers to vertex 7 of 4"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3", "4 0 1 2 -3"), "face 0 has vertex index -3"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3", "2 0 1"), "face 0 has 2 vertices"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3", "0        "), "face 0 has 0 vertices"},
           Case{replaced(kAsciiQuad, "1 1 0 0", "1 x 0 0"), "bad float \"x\" in vertex 2"},
           Case{replaced(kAsciiQuad, "1 1 0 0", "1 1 0 256"), "bad uchar \"256\" in vertex 2"},
           Case{replaced(kAsciiQuad, "1 1 0 0", "1 1 0 -1"), "bad uchar \"-1\" in vertex 2"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3", "4 0 1 2.5 3"), "bad int \"2.5\" in face 0"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3", "4 0 1 nan 3"), "bad int \"nan\" in face 0"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3", "4 0 1 4294967296 3"),
                "bad int \"4294967296\" in face 0"},
           Case{replaced(kAsciiQuad, "1 1 0 0", std::string("1 1\0 0 0", 8)), "bad float \"1"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3\n", ""), "element \"face\" declares 1 records"},
           Case{replaced(kAsciiQuad, "4 0 1 2 3\n", "4 0 1 2\n"), "the data ends inside face 0"},
           Case{kAsciiQuad + "5\n", "unexpected data after the last element"},
           Case{bin.substr(0, bin.size() - 3), "element \"face\" declares 2 records"},
           Case{bin.substr(0, bin.size() - 40), "element \"vertex\" declares 4 records"},
           Case{bin + "x", "unexpected data after the last element"},
       }) {
    const std::string message = plyError(c.bytes);
    EXPECT_EQ(message.rfind("mesh.ply: ", 0), 0u) << message;
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.expect << " -> " << message;
  }
}

TEST(PlyRead, MalformedHeadersThrow) {
  const std::string body(24, '\0');
  const std::vector<std::string> headers{
      "not a ply\n",
      // Binary bytes under an ascii header.
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n",
      "ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n",
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nend_header\n",
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\n",
      "ply\nformat binary_little_endian 1.0\nelement vertex two\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n",
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty half x\nproperty float y\n"
      "property float z\nend_header\n",
  };
  for (const std::string& header : headers)
    EXPECT_NE(plyError(header + body), "no error") << header;
}

TEST(PlyRead, BinaryQuadsAreFannedAndIndicesPastTheVerticesThrow) {
  const std::string face_header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string vertices(48, '\0');
  std::string quad = face_header + vertices + '\4';
  for (const std::int32_t index : {3, 2, 1, 0}) put(quad, index);
  EXPECT_EQ(parsePly(quad, "quad").faces, (std::vector<Triangle>{{3, 2, 1}, {3, 1, 0}}));
  quad[quad.size() - 4] = 4;
  EXPECT_CONTAINS(plyError(quad), "face 0 refers to vertex 4 of 4");
}

TEST(PlyRead, HugeCountsFailBeforeAllocating) {
  const std::string vertices =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100000000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n" +
      std::string(24, '\0');
  EXPECT_CONTAINS(plyError(vertices),
                  "element \"vertex\" declares 100000000000000 records of at least 12 bytes but "
                  "only 24 bytes follow (truncated?)");
  EXPECT_CONTAINS(plyError(replaced(vertices, "binary_little_endian", "ascii")),
                  "records of at least 3 bytes");
  // 2^64 - 1 records of other elements, with and without properties.
  const std::string other = "ply\nformat ascii 1.0\nelement junk 18446744073709551615\n";
  const std::string xyz =
      "element vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  EXPECT_CONTAINS(plyError(other + xyz),
                  "element \"junk\" has 18446744073709551615 records but "
                  "no properties");
  EXPECT_CONTAINS(plyError(other + "property list uint uchar a\n" + xyz + "1 2\n"),
                  "element \"junk\" declares 18446744073709551615 records");

  // A face count, and a polygon or skipped list of 2^32 - 1 items, in a file that has 3 vertices.
  std::string faces =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty uchar x\n"
      "property uchar y\nproperty uchar z\nelement face 4000000000\n"
      "property list uint int vertex_indices\nend_header\n" +
      std::string(9, '\0');
  EXPECT_CONTAINS(plyError(faces), "element \"face\" declares 4000000000 records of at least 16");
  faces = replaced(faces, "face 4000000000", "face 1");
  put(faces, 0xffffffffu), put(faces, 0), put(faces, 1), put(faces, 2);
  EXPECT_CONTAINS(plyError(faces), "the data ends inside face 0");
  EXPECT_CONTAINS(
      plyError(replaced(faces, "vertex_indices", "tags\nproperty list uchar int vertex_indices") +
               std::string(8, '\0')),
      "the data ends inside face 0");
  EXPECT_CONTAINS(plyError(replaced(replaced(faces, "binary_little_endian", "ascii"),
                                    faces.substr(faces.find("end_header\n") + 11),
                                    "0 0 0\n0 0 0\n0 0 0\n4294967295 0 1 2\n")),
                  "the data ends inside face 0");
}

TEST(PlyRead, BadListLengthsAndIndices) {
  std::string faces =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty uchar x\n"
      "property uchar y\nproperty uchar z\nelement face 1\n"
      "property list char uint vertex_indices\nend_header\n" +
      std::string(9, '\0');
  const auto withFace = [&](std::int8_t n, std::vector<std::uint32_t> indices) {
    std::string out = faces;
    put(out, n);
    for (const std::uint32_t i : indices) put(out, i);
    return out;
  };
  ASSERT_EQ(parsePly(withFace(3, {0, 1, 2}), "ok").faces, (std::vector<Triangle>{{0, 1, 2}}));
  EXPECT_CONTAINS(plyError(withFace(-1, {0, 1, 2})), "negative list length -1 in face 0");
  EXPECT_CONTAINS(plyError(withFace(3, {0, 1, 3})), "face 0 refers to vertex 3 of 3");
  EXPECT_CONTAINS(plyError(withFace(3, {0, 1, 0xffffffffu})),
                  "face 0 refers to vertex 4294967295 of 3");
  // Signed indices: a negative one.
  faces = replaced(faces, "char uint", "char int");
  EXPECT_CONTAINS(plyError(withFace(3, {0, 0xffffffffu, 1})), "face 0 has vertex index -1");
  // A negative length in a skipped list too.
  EXPECT_CONTAINS(
      plyError(replaced(replaced(kAsciiQuad, "property uchar red", "property list char int r"),
                        "0 0 0 255\n", "0 0 0 -2\n")),
      "negative list length -2 in vertex 0");
}

TEST(PlyRead, EveryTruncationOrMutationThrowsOrReads) {
  // Whatever the bytes, parsePly returns or throws gridscan::Error; the sanitizers watch for
  // anything worse. Every proper prefix of a binary file is truncated, so throws.
  const std::string bin = binaryQuad();
  for (std::size_t keep = 0; keep < bin.size(); ++keep)
    EXPECT_NE(plyError(bin.substr(0, keep)), "no error") << "kept " << keep;
  for (std::size_t keep = 0; keep < kAsciiQuad.size(); ++keep) {
    try {
      parsePly(kAsciiQuad.substr(0, keep), "cut");
    } catch (const Error&) {
    }
  }
  std::uint32_t x = 1;
  const auto next = [&] {
    x = x * 1664525u + 1013904223u;
    return x >> 8;
  };
  for (const std::string& original : {bin, kAsciiQuad})
    for (int round = 0; round < 3000; ++round) {
      std::string bytes = original;
      for (int k = 0, n = 1 + int(next() % 3); k < n; ++k)
        bytes[next() % bytes.size()] = char(next() % 4 == 0 ? '0' + next() % 10 : next());
      try {
        parsePly(bytes, "mutated");
      } catch (const Error&) {
      }
    }
}

TEST(PlyRead, ReadsAFileAndNamesIt) {
  const std::filesystem::path dir = testing::freshTestDir();
  { std::ofstream(dir / "quad.ply", std::ios::binary) << binaryQuad(); }
  EXPECT_EQ(readPly(dir / "quad.ply").faces.size(), 2u);
  { std::ofstream(dir / "cut.ply", std::ios::binary) << binaryQuad().substr(0, 250); }
  EXPECT_CONTAINS(errorOf([&] { readPly(dir / "cut.ply"); }), (dir / "cut.ply").string() + ": ");
  EXPECT_CONTAINS(errorOf([&] { readPly(dir / "missing.ply"); }),
                  (dir / "missing.ply").string() + ": cannot open");
  EXPECT_CONTAINS(errorOf([&] { readPly(dir); }), "is a directory");
}

}  // namespace
}  // namespace gridscan
