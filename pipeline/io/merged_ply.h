// The merged mesh (pipeline/merge/merged_mesh.h) as a binary little-endian PLY, streamed: the
// vertices and faces are made from the patches' depths and cell codes as they are written, so
// the whole mesh never sits in memory (a few bytes a pixel of one patch at a time). ply_read.h
// reads it back.
//
// Vertices are the measured points that the triangles use, float x y z in mm in the world frame,
// patch by patch and each in pixel order; faces are `property list uchar int vertex_indices`,
// counter-clockwise seen from their patch's camera, patch by patch in cell_mesh.h's order, then
// the seam triangles in the mesh's order.
// Comments say `gridscan merged mesh`, `frame world` and `patches N`.
#pragma once

#include <filesystem>
#include <span>

#include "pipeline/core/depth_patch.h"
#include "pipeline/merge/merged_mesh.h"

namespace gridscan {

// Throws gridscan::Error, and leaves `path` as it was, when `mesh` is not of `patches` (another
// count or size, invalid codes, a triangle on a pixel without a point, a seam triangle on a pixel
// that no grid triangle uses), when it has more
// vertices than an int index can address, or when the file cannot be written.
void writeMergedPly(const std::filesystem::path& path, std::span<const DepthPatch> patches,
                    const MergedMesh& mesh);

}  // namespace gridscan
