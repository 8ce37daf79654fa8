// Overlap removal and averaging (paper 5): where aligned patches measure the same surface, each
// spot is kept in one patch, averaged there over every patch that measures it, and masked (NaN) in
// the others. The result is still depth arrays, ready for the merge into one mesh.
//
// A point p of patch j meets patch i by projection (paper 4.3): p's camera ray, moved into i's
// camera frame, is intersected with the triangle of i's grid triangulation (cell_mesh.h) that p
// projects into. The intersection is i's measurement of the surface along p's ray: the depth i
// gives at p. It is the same spot when it lies within `max_distance` of p along the surface normal
// and the triangle faces p's side (so the two sides of a thin wall stay apart), and p's normal
// differs by less than `max_normal_angle_deg` from its three vertices' normals (so a triangle
// that joins two faces across a crease does not round the crease off in the mean). The normals
// compared are means over the 9x9 pixels around (normal_smoothing.h).
//
// Each measurement has the weight (B cos(theta))^2: B the fringe modulation (the patch's
// confidence, 1 without one), theta the angle between the camera ray and the surface normal. The
// phase noise goes as 1/B, and a surface seen obliquely is sampled sparsely and with mixed pixels.
// Weights are averaged over the 9x9 pixels around (those with a normal): the modulation and the
// normals scatter from pixel to pixel, and a spot's owner chosen on them would scatter with them.
// A point without a normal (no connected neighbour) weighs 0. Then, on the input data, so that the
// result does not depend on the order of the patches:
//   1. p is masked when some patch i measures its spot with a larger weight (the interpolation
//      of the triangle's vertex weights), compared in steps of a factor 2^(1/4), or an equal one
//      and i comes first: where patches see a surface alike, it stays whole in the first of them
//      instead of scattering between them pixel by pixel;
//   2. a masked p comes back when no vertex of the triangles that beat it stays: a spot that two
//      patches each yield to the other stays in both, never in neither, so removal makes no hole;
//   3. a kept p takes the weighted mean of its own depth and every patch's depth at p; a point
//      without a normal, matched without the normal test, keeps its own depth.
// Confidence and texture are left as they were.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/geometry/connectivity.h"

namespace gridscan {

struct OverlapOptions {
  // Farthest a patch's surface may lie from a point, along the normal, and be the same spot (mm):
  // a few times the depth noise plus the alignment error. Positive.
  float max_distance = 0.2f;
  // Largest angle between the normals of one spot (degrees, 0 to 180). The per-point normals
  // (normals.h, central differences) of a decoded patch (0.04 mm noise, 0.14 mm sampling)
  // scatter by about 10 degrees, their 9x9 means by about 1; 20 keeps those and cuts most
  // triangles across the part's 45 and 90 degree edges.
  float max_normal_angle_deg = 20.0f;
  // The triangulation of the patches that points are matched against (triangulate.h).
  ConnectivityOptions connectivity;
  // Source rows run on this many threads (0 = one per hardware thread); any count gives the same
  // depths.
  int threads = 1;
  // Called from the calling thread as the work goes: steps done of the total (two per patch).
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct OverlapPatchCounts {
  std::size_t points = 0;    // valid points before
  std::size_t masked = 0;    // points removed: another patch measures them better
  std::size_t averaged = 0;  // kept points that took another patch's depth into their mean
};

struct OverlapReport {
  std::vector<OverlapPatchCounts> patches;  // one per patch, in order
  // Ordered pairs (j, i) in which some point of j met patch i.
  std::size_t overlapping_pairs = 0;
};

// Removes and averages the overlaps of `patches`, placed in the world by their poses, in place.
// Throws gridscan::Error on invalid options (nothing is changed then).
OverlapReport removeOverlaps(std::span<DepthPatch> patches, const OverlapOptions& options = {});

}  // namespace gridscan
