#include "pipeline/merge/internal/seam_stitching.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "pipeline/internal/row_bands.h"
#include "pipeline/merge/internal/triangle_crossing.h"

namespace gridscan::detail {
namespace {

// An edge that one kept triangle of its patch uses, in that triangle's (counter-clockwise) order,
// with the triangle's third vertex: pixels v * width + u.
struct BoundaryEdge {
  std::int32_t from, to, third;
};

// The boundary edges of `cells` in triangle order, and in `on_boundary` (sized to the patch) the
// pixels they touch. A grid edge is shared by at most two triangles: a byte per kind of edge per
// pixel (right, down, and the two diagonals) counts its uses.
std::vector<BoundaryEdge> boundaryEdges(const CellMesh& cells,
                                        std::vector<std::uint8_t>& on_boundary) {
  const std::int32_t w = cells.width;
  const std::size_t pixels = std::size_t(cells.width) * std::size_t(cells.height);
  const auto key = [w](std::int32_t p, std::int32_t q) {
    const std::int32_t lo = std::min(p, q), step = std::max(p, q) - lo;
    const int kind = step == 1 ? 0 : step == w ? 1 : step == w + 1 ? 2 : 3;
    return std::size_t(lo) * 4 + std::size_t(kind);
  };
  std::vector<std::uint8_t> uses(pixels * 4, 0);
  forEachTriangle(cells, [&](const GridMesh::Triangle& t) {
    for (int k = 0; k < 3; ++k) ++uses[key(std::int32_t(t[k]), std::int32_t(t[(k + 1) % 3]))];
  });
  std::vector<BoundaryEdge> edges;
  on_boundary.assign(pixels, 0);
  forEachTriangle(cells, [&](const GridMesh::Triangle& t) {
    for (int k = 0; k < 3; ++k) {
      const auto p = std::int32_t(t[k]), q = std::int32_t(t[(k + 1) % 3]);
      if (uses[key(p, q)] != 1) continue;
      edges.push_back({p, q, std::int32_t(t[(k + 2) % 3])});
      on_boundary[std::size_t(p)] = on_boundary[std::size_t(q)] = 1;
    }
  });
  return edges;
}

// Whether X lies on triangle (a, b, c): within `distance` of its plane, inside it seen along its
// normal.
bool onTriangle(const Eigen::Vector3f& x, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                const Eigen::Vector3f& c, float distance) {
  const Eigen::Vector3f e1 = b - a, e2 = c - a, n = e1.cross(e2);
  const float area2 = n.squaredNorm();
  if (!(area2 > 0)) return false;
  const Eigen::Vector3f r = x - a;
  if (!(std::abs(r.dot(n)) <= distance * std::sqrt(area2))) return false;
  const float b1 = r.cross(e2).dot(n) / area2, b2 = e1.cross(r).dot(n) / area2;
  return b1 >= 0 && b2 >= 0 && b1 + b2 <= 1;
}

// Whether triangle `t` (in patch frame F, `to[k]` taking F into patch k's) overlaps a kept
// triangle of any patch: one's centroid on the other, either way, as the merge's rule. The kept
// triangles looked at are those of the cells that t's corners project into, one cell around.
bool overlapsKept(std::span<const DepthPatch> patches, std::span<const CellMesh> meshes,
                  const std::vector<RelativeFrame>& to, const std::array<Eigen::Vector3f, 3>& t,
                  float distance) {
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const DepthPatch& patch = patches[k];
    const CellMesh& cells = meshes[k];
    std::array<Eigen::Vector3f, 3> in_k;
    double u_lo = 1e9, u_hi = -1e9, v_lo = 1e9, v_hi = -1e9;
    bool behind = false;
    for (int i = 0; i < 3; ++i) {
      in_k[std::size_t(i)] = to[k].rotation * t[std::size_t(i)] + to[k].translation;
      if (!(in_k[std::size_t(i)].z() > 0)) behind = true;
      const Eigen::Vector2d px = patch.camera().project(in_k[std::size_t(i)].cast<double>());
      u_lo = std::min(u_lo, px.x()), u_hi = std::max(u_hi, px.x());
      v_lo = std::min(v_lo, px.y()), v_hi = std::max(v_hi, px.y());
    }
    if (behind || !(u_hi - u_lo < 16 && v_hi - v_lo < 16)) continue;
    const Eigen::Vector3f c_k = (in_k[0] + in_k[1] + in_k[2]) / 3;
    const int u0 = std::max(0, int(std::floor(u_lo)) - 1),
              u1 = std::min(cells.cellColumns() - 1, int(std::floor(u_hi)) + 1);
    const int v0 = std::max(0, int(std::floor(v_lo)) - 1),
              v1 = std::min(cells.cellRows() - 1, int(std::floor(v_hi)) + 1);
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const std::uint8_t code =
            cells.codes[std::size_t(v) * std::size_t(cells.cellColumns()) + std::size_t(u)];
        for (const std::uint8_t bit : {kFirstTriangle, kSecondTriangle}) {
          if (!(code & bit)) continue;
          const std::array<std::int32_t, 3> pixels = cellTriangle(code, bit, u, v, patch.width());
          const Eigen::Vector3f a = pixelPoint(patch, pixels[0]), b = pixelPoint(patch, pixels[1]),
                                c = pixelPoint(patch, pixels[2]);
          if (onTriangle((a + b + c) / 3, in_k[0], in_k[1], in_k[2], distance) ||
              onTriangle(c_k, a, b, c, distance))
            return true;
        }
      }
  }
  return false;
}

}  // namespace

std::vector<SeamTriangle> stitchSeams(std::span<const DepthPatch> patches,
                                      std::span<const CellMesh> meshes, float reach,
                                      float max_distance, int threads) {
  const std::size_t count = patches.size();
  std::vector<std::vector<BoundaryEdge>> edges(count);
  std::vector<std::vector<std::uint8_t>> on_boundary(count);
  for (std::size_t j = 0; j < count; ++j) edges[j] = boundaryEdges(meshes[j], on_boundary[j]);

  std::vector<SeamTriangle> seams;
  for (std::size_t j = 0; j < count; ++j) {
    const DepthPatch& patch = patches[j];
    std::vector<RelativeFrame> to(count);
    for (std::size_t i = 0; i < count; ++i) to[i] = relativeFrame(patch, patches[i]);
    const std::vector<BoundaryEdge>& boundary = edges[j];
    std::vector<std::optional<SeamTriangle>> found(boundary.size());
    forRowBands(int(boundary.size()), threads, [&](int begin, int end) {
      for (int e = begin; e < end; ++e) {
        const BoundaryEdge& edge = boundary[std::size_t(e)];
        const Eigen::Vector3f p = pixelPoint(patch, edge.from), q = pixelPoint(patch, edge.to),
                              t = pixelPoint(patch, edge.third);
        const Eigen::Vector3f side = (q - p).cross(t - p);
        const float length = (q - p).norm();
        if (!(side.norm() > 0) || !(length > 0)) continue;
        const Eigen::Vector3f plane = side.normalized(), mid = (p + q) / 2;
        const float limit = reach * length;
        // The vertex that sees the edge under the largest angle: the strip's Delaunay
        // triangle on this side, on which the edges of the other side agree (the vertex nearest
        // the midpoint left a quarter more open, where ties split a quad both ways).
        float best_cos = 1;
        std::size_t best_patch = count;
        std::int32_t best_pixel = 0;
        Eigen::Vector3f best_point;
        for (std::size_t i = 0; i < count; ++i) {
          if (i == j) continue;
          const DepthPatch& other = patches[i];
          const Eigen::Vector3f m = to[i].rotation * mid + to[i].translation;
          if (!(m.z() > 0)) continue;
          const Eigen::Vector2d pixel = other.camera().project(m.cast<double>());
          const CameraIntrinsics& in = other.camera().intrinsics();
          // The reach in the other patch's pixels, at the midpoint's depth.
          const int r = std::min(8, int(std::ceil(limit * float(in.fx) / m.z())) + 1);
          const int u0 = int(std::lround(pixel.x())), v0 = int(std::lround(pixel.y()));
          if (u0 < -r || v0 < -r || u0 >= other.width() + r || v0 >= other.height() + r) continue;
          const Eigen::Matrix3f back = to[i].rotation.transpose();
          for (int v = std::max(0, v0 - r); v <= std::min(other.height() - 1, v0 + r); ++v)
            for (int u = std::max(0, u0 - r); u <= std::min(other.width() - 1, u0 + r); ++u) {
              const std::int32_t k = v * other.width() + u;
              if (!on_boundary[i][std::size_t(k)]) continue;
              // The candidate in this patch's frame.
              const Eigen::Vector3f c = back * (other.point(u, v) - to[i].translation);
              if (!((c - mid).norm() < limit)) continue;
              const float cos_angle = (p - c).normalized().dot((q - c).normalized());
              if (!(cos_angle < best_cos)) continue;
              // The new triangle (q, p, c) continues the surface past the edge: its normal
              // agrees with the edge's triangle's, within 60 degrees.
              const Eigen::Vector3f normal = (p - q).cross(c - q);
              if (!(normal.dot(plane) > 0.5f * normal.norm())) continue;
              best_cos = cos_angle, best_patch = i, best_pixel = k, best_point = c;
            }
        }
        // Where the gap is not one (the patches' kept parts still lie on one another there),
        // or where a patch's surface goes on under it, the new triangle would overlap kept ones:
        // no kept triangle's centroid may lie on it, nor its centroid on a kept triangle.
        if (best_patch == count ||
            overlapsKept(patches, meshes, to, {q, p, best_point}, max_distance))
          continue;
        found[std::size_t(e)] = {MeshVertex{std::uint32_t(j), edge.to},
                                 MeshVertex{std::uint32_t(j), edge.from},
                                 MeshVertex{std::uint32_t(best_patch), best_pixel}};
      }
    });
    for (const std::optional<SeamTriangle>& seam : found)
      if (seam) seams.push_back(*seam);
  }
  return seams;
}

}  // namespace gridscan::detail
