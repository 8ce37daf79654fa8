#include "pipeline/merge/internal/triangle_crossing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/core/pose.h"

namespace gridscan::detail {

SameSpot sameSpot(const char* what, float max_distance, float max_normal_angle_deg,
                  const ConnectivityOptions& connectivity, int threads) {
  const std::string name(what);
  if (!(max_distance > 0) || !std::isfinite(max_distance))
    throw Error(name + ": max_distance must be a positive number of mm");
  if (!(max_normal_angle_deg >= 0 && max_normal_angle_deg <= 180))
    throw Error(name + ": max_normal_angle_deg must be 0 to 180");
  if (!(connectivity.max_slope > 0))
    throw Error(name + ": connectivity max_slope must be a positive number");
  if (threads < 0) throw Error(name + ": threads must not be negative");
  return {max_distance, float(std::cos(max_normal_angle_deg * std::numbers::pi / 180))};
}

RelativeFrame relativeFrame(const DepthPatch& from, const DepthPatch& to) {
  const Pose from_to = to.pose().inverse() * from.pose();
  return {from_to.rotation.cast<float>(), from_to.translation.cast<float>()};
}

std::array<std::int32_t, 3> cellTriangle(std::uint8_t code, std::uint8_t triangle, int u, int v,
                                         int width) {
  const std::int32_t a = v * width + u, b = a + 1, c = a + width, d = c + 1;
  if (code & kDiagonalAD)
    return triangle == kFirstTriangle ? std::array{a, d, b} : std::array{a, c, d};
  return triangle == kFirstTriangle ? std::array{a, c, b} : std::array{b, c, d};
}

CrossedSurface::CrossedSurface(const DepthPatch& patch, const NormalMap& normals,
                               const CellMesh& cells)
    : patch(&patch), normals(&normals), cells(&cells) {
  const CameraIntrinsics& in = patch.camera().intrinsics();
  fx = float(in.fx), fy = float(in.fy), cx = float(in.cx), cy = float(in.cy);
  k1 = float(in.distortion.k1), k2 = float(in.distortion.k2), k3 = float(in.distortion.k3);
  p1 = float(in.distortion.p1), p2 = float(in.distortion.p2);
}

namespace {

// The ray against one triangle (vertices in the surface's frame, out.vertex their pixels): the
// crossing's depth and barycentric coordinates into `out` when it is the same spot.
bool crossTriangle(const Eigen::Vector3f (&vertex)[3], const NormalMap& normals,
                   const Eigen::Vector3f& o, const Eigen::Vector3f& d, float z,
                   const Eigen::Vector3f& normal, const SameSpot& spot, Crossing& out) {
  // Moller-Trumbore: o + t d = vertex 0 + b1 e1 + b2 e2.
  const Eigen::Vector3f e1 = vertex[1] - vertex[0], e2 = vertex[2] - vertex[0];
  const Eigen::Vector3f pvec = d.cross(e2);
  const float det = e1.dot(pvec);
  if (!(std::abs(det) > 0)) return false;
  const Eigen::Vector3f tvec = o - vertex[0];
  const float b1 = tvec.dot(pvec) / det;
  const Eigen::Vector3f qvec = tvec.cross(e1);
  const float b2 = d.dot(qvec) / det;
  const float t = e2.dot(qvec) / det;
  const float b0 = 1 - b1 - b2;
  // The point projects into the cell, but its distance from the surface moves the crossing a
  // little: half a triangle outside is still this triangle's plane, farther is another's.
  constexpr float kMargin = -0.5f;
  if (!(b0 >= kMargin && b1 >= kMargin && b2 >= kMargin)) return false;
  Eigen::Vector3f face = e1.cross(e2).normalized();
  if (face.dot(vertex[0]) > 0) face = -face;
  if (!(std::abs(t - z) * std::abs(d.dot(face)) <= spot.max_distance)) return false;
  if (!std::isnan(normal.x())) {
    if (!(normal.dot(face) > 0)) return false;
    // A vertex without a normal says nothing.
    for (int k = 0; k < 3 && spot.vertex_normals; ++k) {
      const auto i = std::size_t(out.vertex[k]);
      if (Eigen::Vector3f(normals.x[i], normals.y[i], normals.z[i]).dot(normal) <
          spot.cos_max_angle)
        return false;
    }
  }
  const float c0 = std::clamp(b0, 0.0f, 1.0f), c1 = std::clamp(b1, 0.0f, 1.0f),
              c2 = std::clamp(b2, 0.0f, 1.0f), sum = c0 + c1 + c2;
  out.depth = t;
  out.barycentric[0] = c0 / sum, out.barycentric[1] = c1 / sum, out.barycentric[2] = c2 / sum;
  return true;
}

}  // namespace

bool crossSurface(const CrossedSurface& surface, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                  float z, const Eigen::Vector3f& normal, const SameSpot& spot, Crossing& out) {
  const Eigen::Vector3f p = o + z * d;
  if (!(p.z() > 0)) return false;
  const DepthPatch& patch = *surface.patch;
  const CrossedSurface& s = surface;
  const float x = p.x() / p.z(), y = p.y() / p.z();
  const float r2 = x * x + y * y;
  const float radial = 1 + r2 * (s.k1 + r2 * (s.k2 + r2 * s.k3));
  const float pu = s.fx * (x * radial + 2 * s.p1 * x * y + s.p2 * (r2 + 2 * x * x)) + s.cx;
  const float pv = s.fy * (y * radial + s.p1 * (r2 + 2 * y * y) + 2 * s.p2 * x * y) + s.cy;
  const int w = patch.width(), h = patch.height();
  if (!(pu >= 0 && pu < float(w - 1) && pv >= 0 && pv < float(h - 1))) return false;
  const int u0 = int(pu), v0 = int(pv);
  // Far off axis a distortion polynomial turns back and maps points into the image that are not
  // there: the cell's own ray must point where p is.
  if (std::abs(patch.camera().rayX()(u0, v0) - x) * s.fx +
          std::abs(patch.camera().rayY()(u0, v0) - y) * s.fy >
      4)
    return false;
  const std::int32_t cell = v0 * (w - 1) + u0;
  const std::uint8_t code = surface.cells->codes[std::size_t(cell)];
  const float fu = pu - float(u0), fv = pv - float(v0);
  // The triangle of the cell that holds (fu, fv) first, then the cell's other one: the point
  // lies off the surface a little, and where the first is missing the other may hold it.
  const bool ad = code & kDiagonalAD;
  const bool first_holds = ad ? fu >= fv : fu + fv <= 1;
  const std::uint8_t order[2] = {first_holds ? kFirstTriangle : kSecondTriangle,
                                 first_holds ? kSecondTriangle : kFirstTriangle};
  for (const std::uint8_t triangle : order) {
    if (!(code & triangle)) continue;
    const std::array<std::int32_t, 3> pixels = cellTriangle(code, triangle, u0, v0, w);
    Eigen::Vector3f vertex[3];
    for (int k = 0; k < 3; ++k) {
      vertex[k] = pixelPoint(patch, pixels[k]);
      out.vertex[k] = pixels[k];
    }
    if (crossTriangle(vertex, *surface.normals, o, d, z, normal, spot, out)) {
      out.cell = cell;
      out.triangle = triangle;
      return true;
    }
  }
  return false;
}

}  // namespace gridscan::detail
