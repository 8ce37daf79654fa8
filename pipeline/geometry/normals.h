// Normal vectors of a grid patch (paper 4.2, Eq. 6), per triangle and per point.
//
// Per point: the point P = ray * depth and its four neighbours give two tangents, along the row
// (P(u+1, v) - P(u-1, v)) and along the column (P(u, v+1) - P(u, v-1)), differences of the 3D
// points, and the normal is their cross product. A neighbour that is missing or not connected to P
// (connectivity.h) is replaced by P itself, giving a one-sided difference; with neither neighbour
// along a row or a column there is no tangent there, and the normal is NaN.
//
// Every normal is unit length and faces the camera: n . P < 0.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/representations.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/geometry/connectivity.h"
#include "pipeline/geometry/grid_mesh.h"

namespace gridscan {

// Unit normals per pixel, as three float grids (x, y, z components, camera frame), NaN in all three
// where no normal was made.
struct NormalMap {
  Grid<float> x, y, z;

  int width() const { return x.width(); }
  int height() const { return x.height(); }
  bool valid(int u, int v) const { return !std::isnan(x(u, v)); }
  Eigen::Vector3f operator()(int u, int v) const { return {x(u, v), y(u, v), z(u, v)}; }
  std::size_t bytes() const { return x.bytes() + y.bytes() + z.bytes(); }
};

// Per-point normals of `patch`, its rows split into `threads` bands run in parallel (0 = one per
// hardware thread). Throws gridscan::Error on invalid options or a negative thread count.
NormalMap pointNormals(const DepthPatch& patch, const ConnectivityOptions& options = {},
                       int threads = 1);

// The same into `normals`, reusing its grids when they have the patch's size.
void pointNormals(const DepthPatch& patch, NormalMap& normals,
                  const ConnectivityOptions& options = {}, int threads = 1);

// The same rule through the GridSurface interface, for the paper's other representations.
// Instantiated for PointArray, PointerArray, DepthArray and DepthPatch (pointNormals<DepthPatch>
// runs this reference path on a patch).
template <GridSurface S>
NormalMap pointNormals(const S& surface, const ConnectivityOptions& options = {});

// One unit normal per triangle of `mesh`, in expand()'s order, which must have been made from
// `patch` (same size and valid codes, else gridscan::Error): (p1 - p0) x (p2 - p0) normalised,
// which faces the camera. The triangles are visited from the codes, with no index list.
std::vector<Eigen::Vector3f> triangleNormals(const DepthPatch& patch, const CellMesh& mesh);

// The same per triangle of an index list (the reference triangulation's, on the paper's
// representations); instantiated as pointNormals is.
template <GridSurface S>
std::vector<Eigen::Vector3f> triangleNormals(const S& surface, const GridMesh& mesh);

}  // namespace gridscan
