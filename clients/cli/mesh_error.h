// A mesh (a merged one, world frame) against the simulator's truth surface: how far each vertex
// lies from it, along the vertex's normal. What `gridscan sim check-mesh` and make demo print.
#pragma once

#include <cstddef>

#include "pipeline/io/ply_read.h"
#include "sim/scene/scene.h"

namespace gridscan::cli {

struct MeshError {
  std::size_t vertices = 0;
  std::size_t measured = 0;  // vertices with a truth surface within `reach` along their normal
  double rms_um = 0;         // over `measured`
  double p99_um = 0;
  double max_um = 0;
};

// Each vertex of `mesh` with a normal (the area-weighted mean of its faces') is cast against the
// scene's surfaces from `reach` mm out along its normal back through it, up to `reach` beyond: the
// nearest hit's distance to the vertex. Vertices of no face, or with no hit, are not measured.
MeshError meshError(const PlyData& mesh, const sim::Scene& scene, double reach = 1.0);

}  // namespace gridscan::cli
