#include "pipeline/geometry/normals.h"

#include <limits>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/internal/branchless.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

template <typename T>
struct V3 {
  T x, y, z;
};

template <typename T>
inline V3<T> difference(const V3<T>& a, const V3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}

// `v` where `keep`, else zero: one AND with a mask once vectorised.
template <typename T>
inline V3<T> keep(bool keep, const V3<T>& v) {
  return {detail::select(keep, v.x, T(0)), detail::select(keep, v.y, T(0)),
          detail::select(keep, v.z, T(0))};
}

// The normal at p from its row neighbours l, r and column neighbours up, dn (NaN depth = missing),
// in straight-line code (branchless.h), so the row loop vectorises. Each tangent is the sum of the
// differences to the connected neighbours on either side: the central difference where both are
// connected, one-sided where one is, zero (then no normal) where neither is.
template <typename T>
inline V3<T> normalAt(const V3<T>& p, const V3<T>& l, const V3<T>& r, const V3<T>& up,
                      const V3<T>& dn, T row, T column) {
  const bool cl = connected(p.z, l.z, row), cr = connected(p.z, r.z, row);
  const bool cu = connected(p.z, up.z, column), cd = connected(p.z, dn.z, column);
  const V3<T> ra = keep(cr, difference(r, p)), la = keep(cl, difference(p, l));
  const V3<T> db = keep(cd, difference(dn, p)), ub = keep(cu, difference(p, up));
  const T ax = ra.x + la.x, ay = ra.y + la.y, az = ra.z + la.z;
  const T bx = db.x + ub.x, by = db.y + ub.y, bz = db.z + ub.z;
  // column tangent x row tangent: (0, 1, 0) x (1, 0, 0) = (0, 0, -1), towards the camera.
  const T nx = by * az - bz * ay, ny = bz * ax - bx * az, nz = bx * ay - by * ax;
  const bool made = (cl | cr) & (cu | cd);
  const T facing = detail::select(nx * p.x + ny * p.y + nz * p.z > 0, T(-1), T(1));
  const T scale = detail::select(made, facing, std::numeric_limits<T>::quiet_NaN()) *
                  detail::inverseSqrt(nx * nx + ny * ny + nz * nz);
  return {nx * scale, ny * scale, nz * scale};
}

// Normals of pixels [u_begin, u_end) of one row into the output rows nx, ny, nz. `d`, `rx`, `ry`
// point at the row in the depth and ray grids (the rows above and below are `stride` away); the
// flags say which neighbours exist (not past the patch's border), so that the interior call, the
// hot loop, has no tests and a single index. The restrict-qualified outputs let it vectorise
// without run-time alias checks.
template <bool kLeft, bool kRight, bool kUp, bool kDown>
GRIDSCAN_ROW_LOOP void normalsOfRow(const float* d, const float* rx, const float* ry,
                                    std::ptrdiff_t stride, float* __restrict nx,
                                    float* __restrict ny, float* __restrict nz, int u_begin,
                                    int u_end, const EdgeThresholds& t) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const V3<float> none{nan, nan, nan};
  auto point = [&](std::ptrdiff_t i) { return V3<float>{rx[i] * d[i], ry[i] * d[i], d[i]}; };
  for (int u = u_begin; u < u_end; ++u) {
    const V3<float> l = kLeft ? point(u - 1) : none, r = kRight ? point(u + 1) : none;
    const V3<float> up = kUp ? point(u - stride) : none, dn = kDown ? point(u + stride) : none;
    const V3<float> n = normalAt(point(u), l, r, up, dn, t.row, t.column);
    nx[u] = n.x;
    ny[u] = n.y;
    nz[u] = n.z;
  }
}

// One row: the first and last columns apart, as they lack a left or right neighbour.
template <bool kUp, bool kDown>
void normalsOfRow(const float* d, const float* rx, const float* ry, int w, float* nx, float* ny,
                  float* nz, const EdgeThresholds& t) {
  if (w == 1) return normalsOfRow<false, false, kUp, kDown>(d, rx, ry, w, nx, ny, nz, 0, 1, t);
  normalsOfRow<false, true, kUp, kDown>(d, rx, ry, w, nx, ny, nz, 0, 1, t);
  normalsOfRow<true, true, kUp, kDown>(d, rx, ry, w, nx, ny, nz, 1, w - 1, t);
  normalsOfRow<true, false, kUp, kDown>(d, rx, ry, w, nx, ny, nz, w - 1, w, t);
}

void resize(NormalMap& normals, int w, int h) {
  if (normals.width() == w && normals.height() == h) return;
  normals.x = Grid<float>(w, h);
  normals.y = Grid<float>(w, h);
  normals.z = Grid<float>(w, h);
}

template <typename T>
inline V3<T> cross(const V3<T>& a, const V3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

template <typename T>
inline Eigen::Vector3f triangleNormal(const V3<T>& p0, const V3<T>& p1, const V3<T>& p2) {
  const V3<T> n = cross(difference(p1, p0), difference(p2, p0));
  const T inv = T(1) / std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  return {float(n.x * inv), float(n.y * inv), float(n.z * inv)};
}

template <typename Mesh>
void requireMeshOf(const Mesh& mesh, int w, int h) {
  if (mesh.width != w || mesh.height != h)
    throw Error("triangle normals: the mesh is for a " + std::to_string(mesh.width) + "x" +
                std::to_string(mesh.height) + " patch, not " + std::to_string(w) + "x" +
                std::to_string(h));
}

}  // namespace

void pointNormals(const DepthPatch& patch, NormalMap& normals, const ConnectivityOptions& options,
                  int threads) {
  const EdgeThresholds t(patch.camera().intrinsics(), options);
  if (threads < 0) throw Error("point normals: threads must not be negative");
  const int w = patch.width(), h = patch.height();
  resize(normals, w, h);
  detail::forRowBands(h, threads, [&](int v_begin, int v_end) {
    for (int v = v_begin; v < v_end; ++v) {
      const float* d = patch.depth().row(v);
      const float* rx = patch.camera().rayX().row(v);
      const float* ry = patch.camera().rayY().row(v);
      float *nx = normals.x.row(v), *ny = normals.y.row(v), *nz = normals.z.row(v);
      if (h == 1)
        normalsOfRow<false, false>(d, rx, ry, w, nx, ny, nz, t);
      else if (v == 0)
        normalsOfRow<false, true>(d, rx, ry, w, nx, ny, nz, t);
      else if (v + 1 < h)
        normalsOfRow<true, true>(d, rx, ry, w, nx, ny, nz, t);
      else
        normalsOfRow<true, false>(d, rx, ry, w, nx, ny, nz, t);
    }
  });
}

NormalMap pointNormals(const DepthPatch& patch, const ConnectivityOptions& options, int threads) {
  NormalMap normals;
  pointNormals(patch, normals, options, threads);
  return normals;
}

template <GridSurface S>
NormalMap pointNormals(const S& surface, const ConnectivityOptions& options) {
  using T = typename S::Scalar;
  const EdgeThresholds t(surface.camera().intrinsics(), options);
  const int w = surface.width(), h = surface.height();
  NormalMap normals;
  resize(normals, w, h);
  const T nan = std::numeric_limits<T>::quiet_NaN();
  auto point = [&](int u, int v) {
    if (u < 0 || v < 0 || u >= w || v >= h || !surface.valid(u, v)) return V3<T>{nan, nan, nan};
    const auto p = surface.point(u, v);
    return V3<T>{T(p.x()), T(p.y()), T(p.z())};
  };
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const V3<T> n = normalAt(point(u, v), point(u - 1, v), point(u + 1, v), point(u, v - 1),
                               point(u, v + 1), T(t.row), T(t.column));
      normals.x(u, v) = float(n.x);
      normals.y(u, v) = float(n.y);
      normals.z(u, v) = float(n.z);
    }
  return normals;
}

std::vector<Eigen::Vector3f> triangleNormals(const DepthPatch& patch, const CellMesh& mesh) {
  requireMeshOf(mesh, patch.width(), patch.height());
  requireValidCodes(mesh, "triangle normals");
  const float* d = patch.depth().data();
  const float* rx = patch.camera().rayX().data();
  const float* ry = patch.camera().rayY().data();
  auto point = [&](std::uint32_t i) { return V3<float>{rx[i] * d[i], ry[i] * d[i], d[i]}; };
  std::vector<Eigen::Vector3f> normals;
  normals.reserve(triangleCount(mesh));
  forEachTriangle(mesh, [&](const GridMesh::Triangle& tri) {
    normals.push_back(triangleNormal(point(tri[0]), point(tri[1]), point(tri[2])));
  });
  return normals;
}

template <GridSurface S>
std::vector<Eigen::Vector3f> triangleNormals(const S& surface, const GridMesh& mesh) {
  using T = typename S::Scalar;
  requireMeshOf(mesh, surface.width(), surface.height());
  const auto w = std::uint32_t(surface.width());
  auto point = [&](std::uint32_t i) {
    const auto p = surface.point(int(i % w), int(i / w));
    return V3<T>{T(p.x()), T(p.y()), T(p.z())};
  };
  std::vector<Eigen::Vector3f> normals;
  normals.reserve(mesh.triangles.size());
  for (const auto& tri : mesh.triangles)
    normals.push_back(triangleNormal(point(tri[0]), point(tri[1]), point(tri[2])));
  return normals;
}

template NormalMap pointNormals(const PointArray&, const ConnectivityOptions&);
template NormalMap pointNormals(const PointerArray&, const ConnectivityOptions&);
template NormalMap pointNormals(const DepthArray&, const ConnectivityOptions&);
template NormalMap pointNormals(const DepthPatch&, const ConnectivityOptions&);
template std::vector<Eigen::Vector3f> triangleNormals(const PointArray&, const GridMesh&);
template std::vector<Eigen::Vector3f> triangleNormals(const PointerArray&, const GridMesh&);
template std::vector<Eigen::Vector3f> triangleNormals(const DepthArray&, const GridMesh&);
template std::vector<Eigen::Vector3f> triangleNormals(const DepthPatch&, const GridMesh&);

}  // namespace gridscan
