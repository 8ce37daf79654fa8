// TriangleMesh and its PLY reader. PLY: ascii or binary_little_endian 1.0; a "vertex" element with
// float or double x, y, z (other properties skipped) and a "face" element whose first list
// property (vertex_indices or vertex_index) holds the polygons, fan-triangulated. Other elements
// are skipped.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace gridscan::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;  // mm, in the object's frame
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

// Throws gridscan::Error naming the file and what is wrong: not a PLY file, an unsupported format,
// a missing vertex coordinate, a truncated or malformed body, a face index out of range, no faces.
TriangleMesh loadPly(const std::filesystem::path& path);
// The same from a file's bytes; `what` names them in errors.
TriangleMesh parsePly(std::string_view bytes, std::string_view what);

}  // namespace gridscan::sim
