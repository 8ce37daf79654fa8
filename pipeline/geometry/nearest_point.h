// Projective nearest-point search (paper 4.3, Fig. 14). A query point is moved into the target
// patch's camera frame, projected through the target's full camera model (lens distortion
// included) and rounded to a pixel; the nearest valid target point in 3D among the window x window
// pixels centred there is the answer. That is the nearest point of the whole patch whenever the
// surfaces are smooth and the query lies on or near the target surface (the overlap of two views);
// it is not a general nearest-neighbour search, and far from the surface it may miss.
//
// Queries with no valid target pixel in their window, behind the target camera, or outside the cone
// of its view (where the distortion polynomial may fold back) find nothing.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/pose.h"
#include "pipeline/core/representations.h"
#include "pipeline/geometry/normals.h"

namespace gridscan {

struct NearestPointOptions {
  // Side of the searched square of pixels; odd, at least 1.
  int window = 5;
  // Candidates this far away (mm) or farther are not matches.
  float max_distance = std::numeric_limits<float>::infinity();
  // Batched search: source rows run on this many threads, in chunks each takes in turn; 0 means
  // one per hardware thread.
  int threads = 1;
};

struct NearestPoint {
  int u = -1, v = -1;  // target pixel; -1 when nothing was found
  float distance = std::numeric_limits<float>::quiet_NaN();  // mm
  // The target's normal at (u, v) when normals were given, else NaN.
  Eigen::Vector3f normal = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  bool found() const { return u >= 0; }
};

// The nearest point of `target` to `world_point` (world frame, through target.pose()).
// `target_normals`, when given, must be the target's (same size). Throws gridscan::Error on invalid
// options.
NearestPoint nearestPoint(const DepthPatch& target, const Eigen::Vector3d& world_point,
                          const NearestPointOptions& options = {},
                          const NormalMap* target_normals = nullptr);

// The same for a point given in the target camera's frame, on any GridSurface. Instantiated for
// PointArray, PointerArray, DepthArray and DepthPatch.
template <GridSurface S>
NearestPoint nearestPointInCamera(const S& target, const Eigen::Vector3d& camera_point,
                                  const NearestPointOptions& options = {},
                                  const NormalMap* target_normals = nullptr);

// A batched search: one answer per source pixel, in grids of the source's size.
struct NearestPoints {
  Grid<std::int32_t> index;  // the match's target pixel index v * width + u, -1 when none
  Grid<float> distance;      // mm, NaN when none
  NormalMap normal;          // the match's target normal; empty unless target normals were given
};

// For every valid pixel of `source`, the nearest point of `target`, both placed in the world by
// their poses. `out` is reused when its grids have the source's size.
void nearestPoints(const DepthPatch& source, const DepthPatch& target, NearestPoints& out,
                   const NearestPointOptions& options = {},
                   const NormalMap* target_normals = nullptr);
NearestPoints nearestPoints(const DepthPatch& source, const DepthPatch& target,
                            const NearestPointOptions& options = {},
                            const NormalMap* target_normals = nullptr);

// The same through the GridSurface interface, for the paper's representations, which carry no pose:
// `source_to_target` maps source camera coordinates to target camera coordinates. Instantiated for
// source and target both PointArray, PointerArray, DepthArray or DepthPatch (the last runs this
// reference path on patches).
template <GridSurface S>
NearestPoints nearestPoints(const S& source, const Pose& source_to_target, const S& target,
                            const NearestPointOptions& options = {},
                            const NormalMap* target_normals = nullptr);

}  // namespace gridscan
