// The merge (paper 5): patches whose overlaps are removed (overlap_removal.h) become one triangle
// mesh whose vertices are their measured points. Each patch is triangulated on its grid
// (triangulate.h), and where the kept parts of two patches still lie on one another (the narrow
// strip where both kept a spot), the later patch's triangle goes: a triangle of patch j goes when
// its centroid, seen along j's ray, crosses a kept triangle of an earlier patch (overlap removal's
// crossing rule: within max_distance, facing the same side; no normal angle), or when an earlier
// patch's kept triangle's centroid crosses it. So no kept triangle's centroid lies on another
// patch's kept triangle. The seams between the patches' kept parts are not stitched.
//
// The mesh stays as cell codes per patch, a byte a cell; the PLY writer (pipeline/io/merged_ply.h)
// streams the vertices and faces from them.
#pragma once

#include <cstddef>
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
  // Rows run on this many threads (0 = one per hardware thread); any count gives the same mesh.
  int threads = 1;
  // Called from the calling thread as the work goes: patches done of the total.
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct MergedMesh {
  std::vector<CellMesh> patches;  // one per patch, in order: its triangles in the mesh
  std::size_t vertices = 0;       // pixels that some kept triangle uses
  std::size_t triangles = 0;
  std::size_t dropped = 0;  // grid triangles that lay on an earlier patch's
};

// The merged mesh of `patches`, placed in the world by their poses. Throws gridscan::Error on
// invalid options.
MergedMesh mergePatches(std::span<const DepthPatch> patches, const MergeOptions& options = {});

}  // namespace gridscan
