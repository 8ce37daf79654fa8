// Where a ray of one patch crosses another patch's surface, through the triangle of its cell mesh
// that the ray's point projects into (paper 4.3's projection, at the triangle rather than the
// nearest pixel). Internal to pipeline/merge: overlap removal and the merge share it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "pipeline/core/depth_patch.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/geometry/connectivity.h"
#include "pipeline/geometry/normals.h"

namespace gridscan::detail {

// Patch `from`'s camera frame in patch `to`'s (both placed by their poses), in float for the
// crossing: a point or ray direction of `from` is rotation * x (+ translation, from's camera
// centre in to's frame).
struct RelativeFrame {
  Eigen::Matrix3f rotation;
  Eigen::Vector3f translation;
};
RelativeFrame relativeFrame(const DepthPatch& from, const DepthPatch& to);

// The camera-frame point of pixel index v * width + u.
inline Eigen::Vector3f pixelPoint(const DepthPatch& patch, std::int32_t pixel) {
  return patch.point(pixel % patch.width(), pixel / patch.width());
}

// The pixels of triangle `triangle` (kFirstTriangle or kSecondTriangle) of cell (u, v), whose
// code is `code`, in a patch `width` pixels wide: cell_mesh.h's corners and order.
std::array<std::int32_t, 3> cellTriangle(std::uint8_t code, std::uint8_t triangle, int u, int v,
                                         int width);

// A patch as the crossing reads it. Borrowed: the three must outlive the surface and belong to one
// patch (same size).
struct CrossedSurface {
  CrossedSurface(const DepthPatch& patch, const NormalMap& normals, const CellMesh& cells);

  const DepthPatch* patch;
  const NormalMap* normals;
  const CellMesh* cells;
  // The camera's projection in float, inlined in the crossing: every point of a scan is
  // projected into every other patch twice.
  float fx, fy, cx, cy, k1, k2, k3, p1, p2;
};

struct Crossing {
  float depth = 0;              // along the ray, in its own patch's depth (ray z = 1)
  std::int32_t vertex[3] = {};  // the triangle's pixels, v * width + u
  float barycentric[3] = {};    // of the crossing, clamped to the triangle and summing to 1
  std::int32_t cell = 0;        // v * (width - 1) + u
  std::uint8_t triangle = 0;    // kFirstTriangle or kSecondTriangle
};

// What makes a crossing the same spot as the ray's point.
struct SameSpot {
  float max_distance = 0;  // mm along the triangle's normal
  // Least cosine between the point's normal and the triangle's vertices' normals (smoothed ones:
  // a triangle's own normal scatters by tens of degrees with the depth noise, so against it only
  // the side is tested, which keeps a thin wall's two sides apart). A triangle that bridges a
  // crease lies flat to the point and still joins two faces, which an average must not take.
  float cos_max_angle = 0;
  // Whether the vertices' normals are tested at all: for the merge's overlap of triangles a
  // triangle across a crease still overlaps another across it.
  bool vertex_normals = true;
};

// The rule from options: throws gridscan::Error, the message beginning with `what`, unless
// max_distance is a positive number of mm, the angle 0 to 180 degrees, max_slope positive and
// threads not negative.
SameSpot sameSpot(const char* what, float max_distance, float max_normal_angle_deg,
                  const ConnectivityOptions& connectivity, int threads);

// The ray o + z d (o and d in the surface's camera frame; d is the ray's own (x, y, 1) rotated)
// at depth z, with unit normal `normal` (NaN when it has none: then no normal test), against
// `surface`: true and `out` when it crosses the triangle that o + z d projects into within `spot`.
bool crossSurface(const CrossedSurface& surface, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                  float z, const Eigen::Vector3f& normal, const SameSpot& spot, Crossing& out);

}  // namespace gridscan::detail
