// Binary little-endian PLY exports: a patch's points, a CellMesh or a GridMesh over a patch, and a
// general triangle mesh. ply_read.h reads them back.
// Coordinates are millimetres, float32. Every write goes to a temporary file beside the destination
// and is renamed over it, so no reader ever sees a half-written file.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>

#include "pipeline/core/depth_patch.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/geometry/grid_mesh.h"
#include "pipeline/geometry/normals.h"

namespace gridscan {

// What is written for each point of a patch, as a point cloud or as the vertices of a GridMesh.
struct PlyPointOptions {
  // Points (and normals) in the world frame through the patch pose; else in the camera frame.
  bool world_frame = false;
  // Unit normals in the camera frame (pointNormals), the patch's size; NaN where unknown. When
  // given, each point gets `float nx, ny, nz`.
  const NormalMap* normals = nullptr;
  // The patch texture as `float intensity`, when the patch has one.
  bool texture = true;
};

// Vertex element of every valid pixel, in row-major pixel order: float x y z [nx ny nz]
// [intensity]. Throws gridscan::Error when the normals grid has the wrong size or the file cannot
// be written.
void writePlyPoints(const std::filesystem::path& path, const DepthPatch& patch,
                    const PlyPointOptions& options = {});

// The pixels the triangles use become vertices, in ascending pixel order; faces are
// `property list uchar int vertex_indices`. Throws gridscan::Error when the mesh size differs from
// the patch, a triangle refers to a pixel out of range or without a point, or as writePlyPoints.
void writePlyMesh(const std::filesystem::path& path, const DepthPatch& patch, const GridMesh& mesh,
                  const PlyPointOptions& options = {});

// The same file as for expand(mesh), its faces written straight from the codes with no index list.
// Throws gridscan::Error also on invalid codes (requireValidCodes).
void writePlyMesh(const std::filesystem::path& path, const DepthPatch& patch, const CellMesh& mesh,
                  const PlyPointOptions& options = {});

// A general mesh (e.g. the merged one). `normals` is empty or one per vertex. Throws
// gridscan::Error when a face refers to a vertex out of range or with a non-finite coordinate,
// when there are more vertices than an `int` index can address, or when the normals count differs.
void writePlyMesh(const std::filesystem::path& path, std::span<const Eigen::Vector3f> vertices,
                  std::span<const std::array<std::uint32_t, 3>> faces,
                  std::span<const Eigen::Vector3f> normals = {});

}  // namespace gridscan
