// How close a merged mesh lies to the simulator's truth, the same measure for every method of
// bench suite `merge`, in both directions:
//   mesh to truth: each vertex's distance to the scene's surface, the nearer of the surface along
//     the vertex's normal (the area-weighted mean of its faces', cast from 1 mm out to 1 mm in,
//     as clients/cli/mesh_error.h casts) and the nearest truth sample. Both are points of the
//     true surface, so it is never below the true distance, and equal to it where the normal
//     points at the nearest surface point. Averaged with a third of the vertex's faces' area as
//     its weight (an area mean, so that no method gains by where it puts its vertices); vertices
//     of no face are left out;
//   truth to mesh: each truth sample's distance to the nearest point of the mesh's triangles
//     (exact, over Open3D's RaycastingScene BVH).
// Chamfer is the mean of the two means; Hausdorff the larger of the two maxima.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/scene/scene.h"

namespace gridscan::bench {

struct MeshAccuracy {
  double to_truth_mean_um = 0, to_truth_max_um = 0;
  double from_truth_mean_um = 0, from_truth_max_um = 0;
  double chamfer_um() const { return (to_truth_mean_um + from_truth_mean_um) / 2; }
  double hausdorff_um() const { return std::max(to_truth_max_um, from_truth_max_um); }
};

// `vertices` 3 floats each and `faces` 3 indices each (world frame, mm); `truth` the truth samples
// (3 floats each, on the scene's surface). Throws std::invalid_argument for a mesh without faces
// or a face index past the vertices.
MeshAccuracy meshAccuracy(const std::vector<float>& vertices,
                          const std::vector<std::uint32_t>& faces, const std::vector<float>& truth,
                          const sim::Scene& scene);

}  // namespace gridscan::bench
