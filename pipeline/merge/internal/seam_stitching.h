// Closing the seams of the merge (paper 5's zippering, without new vertices): the gap between two
// patches' kept parts is a strip between their boundaries, at most a triangle or two wide. Each
// boundary edge that faces such a gap gets one triangle, to a boundary vertex of another patch
// across it, so the strip fills as two polylines are joined: every edge of either side with a
// vertex of the other. Internal to pipeline/merge: mergePatches calls it.
#pragma once

#include <span>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/merge/merged_mesh.h"

namespace gridscan::detail {

// The seam triangles of the kept meshes `meshes` (one per patch: the merged cell codes):
// for each boundary edge of a patch, the triangle to the boundary vertex of another patch that sees
// the edge under the largest angle (the strip's Delaunay triangle on that side), within `reach`
// edge lengths of the edge's midpoint, on the far side of the edge in its triangle's plane (so the
// new triangle continues the surface with the same orientation), unless it overlaps a kept triangle
// of any patch: one's centroid within `max_distance` mm of the other's plane and inside it. In
// patch order, then edge order, the same for any thread count.
std::vector<SeamTriangle> stitchSeams(std::span<const DepthPatch> patches,
                                      std::span<const CellMesh> meshes, float reach,
                                      float max_distance, int threads);

}  // namespace gridscan::detail
