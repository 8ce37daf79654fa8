// Reading PLY files: our own exports (ply_export.h) read back, and meshes other tools write (the
// simulator's mesh scenes). docs/exports.md describes what is accepted.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace gridscan {

struct PlyData {
  std::vector<Eigen::Vector3f> vertices;  // as stored (our exports: mm), converted to float
  std::vector<Eigen::Vector3f> normals;   // empty unless the vertices have all of nx ny nz
  std::vector<float> intensity;           // empty when the vertices have no intensity
  // Triangles of vertex indices, each polygon of n >= 3 corners fanned out from its first corner
  // into (c0, c1, c2), (c0, c2, c3), ... (n - 2 triangles), in file order; empty without a face
  // element.
  std::vector<std::array<std::uint32_t, 3>> faces;
};

// Parses a PLY file's bytes: format ascii 1.0 or binary_little_endian 1.0, properties of any PLY
// scalar type (char uchar short ushort int uint float double, or int8 .. float64). Needs an
// element "vertex" with scalar x y z; an element "face", if any, needs a list property
// vertex_indices (or vertex_index) of an integer type. All other properties and elements, lists
// included, are skipped. Coordinates are not checked: NaN and infinity pass (an export writes
// NaN normals); a caller that forbids them checks. Throws gridscan::Error "<what>: <problem>" for
// anything else: a bad or unknown header line, a declared count the bytes that follow cannot
// hold (checked before anything is allocated), a truncated body, a malformed ascii number or one
// outside its type, a negative list length, a polygon of fewer than 3 corners, a negative vertex
// index or one past the vertices, data after the last element.
PlyData parsePly(std::string_view bytes, std::string_view what);

// parsePly of the file's bytes, naming the file in errors.
PlyData readPly(const std::filesystem::path& path);

}  // namespace gridscan
