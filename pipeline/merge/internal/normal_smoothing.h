// Means over a square of pixels, for the per-point quantities that the merge compares between
// patches: the normals (central differences, which scatter by about 10 degrees at 0.04 mm depth
// noise and 0.14 mm sampling) and the weights made from them. Internal to pipeline/merge.
#pragma once

#include "pipeline/core/grid.h"
#include "pipeline/geometry/normals.h"

namespace gridscan::detail {

// Each value at a pixel where `where` has a normal becomes the mean of the values at such pixels
// in the (2 radius + 1)^2 square around it; the others stay as they are.
void boxMean(Grid<float>& values, const NormalMap& where, int radius);

// `normals` averaged so (boxMean of each component) and made unit again; NaN where it has none.
NormalMap smoothNormals(const NormalMap& normals, int radius);

}  // namespace gridscan::detail
