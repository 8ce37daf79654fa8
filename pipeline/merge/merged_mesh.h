// The merge (paper 5): patches whose overlaps are removed (overlap_removal.h) become one triangle
// mesh whose vertices are their measured points. Each patch is triangulated on its grid
// (triangulate.h), and where the kept parts of two patches still lie on one another (the narrow
// strip where both kept a spot), the later patch's triangle goes: a triangle of patch j goes when
// its centroid, seen along j's ray, crosses a kept triangle of an earlier patch (overlap removal's
// crossing rule: within max_distance, facing the same side; no normal angle), or when an earlier
// patch's kept triangle's centroid crosses it. So no kept triangle's centroid lies on another
// patch's kept triangle. Then the seams between the patches' kept parts, strips up to a triangle
// or two wide, are stitched with triangles between their boundaries' vertices
// (internal/seam_stitching.h): no vertex is added, every one stays a measured point.
//
// The mesh stays as cell codes per patch, a byte a cell, plus the seams' triangles, a few per
// boundary edge; the PLY writer (pipeline/io/merged_ply.h) streams the vertices and faces from
// them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/geometry/connectivity.h"

namespace gridscan {

struct MergeOptions {
  // The crossing rule, as OverlapOptions's, but for the angle: two triangles facing the same
  // side within max_distance overlap, even across a crease.
  float max_distance = 0.2f;
  ConnectivityOptions connectivity;
  // Whether to stitch the seams, and how far a boundary edge's triangle may reach across a gap,
  // in lengths of the edge (a gap is up to a triangle or two of either patch wide).
  bool stitch = true;
  float seam_reach = 3;
  // Rows run on this many threads (0 = one per hardware thread); any count gives the same mesh.
  int threads = 1;
  // Called from the calling thread as the work goes: patches done of the total.
  std::function<void(std::size_t done, std::size_t total)> progress;
};

// A vertex of the merged mesh: pixel v * width + u of patch `patch`.
struct MeshVertex {
  std::uint32_t patch = 0;
  std::int32_t pixel = 0;
  bool operator==(const MeshVertex&) const = default;
};
// A triangle across a seam: a boundary edge of one patch, reversed, and a boundary vertex of
// another, so it faces the way the edge's own triangle does.
using SeamTriangle = std::array<MeshVertex, 3>;

struct MergedMesh {
  std::vector<CellMesh> patches;    // one per patch, in order: its triangles in the mesh
  std::vector<SeamTriangle> seams;  // their vertices are among the patches' triangles'
  std::size_t vertices = 0;         // pixels that some kept grid triangle uses
  std::size_t triangles = 0;        // grid triangles and seam triangles
  std::size_t dropped = 0;          // grid triangles that lay on an earlier patch's
};

// The merged mesh of `patches`, placed in the world by their poses. Throws gridscan::Error on
// invalid options.
MergedMesh mergePatches(std::span<const DepthPatch> patches, const MergeOptions& options = {});

}  // namespace gridscan
