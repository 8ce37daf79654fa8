// TriangleMesh, a scene shape, and its loader from PLY through readPly (pipeline/io/ply_read.h
// says what it reads: ascii or binary_little_endian, polygons fan-triangulated).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "pipeline/io/ply_read.h"

namespace gridscan::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;  // mm, in the object's frame
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

// The mesh of a parsed PLY file, which must have at least one face and only finite vertex
// coordinates (the ray caster needs both). Throws gridscan::Error "<what>: <problem>" otherwise.
TriangleMesh meshFromPly(PlyData ply, std::string_view what);

// readPly, then meshFromPly. Throws gridscan::Error naming the file for all of readPly's faults
// and the mesh's.
TriangleMesh loadPly(const std::filesystem::path& path);

}  // namespace gridscan::sim
