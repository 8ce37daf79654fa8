#include "pipeline/geometry/triangulate.h"

#include <cstdint>
#include <limits>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/internal/branchless.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

using Triangle = GridMesh::Triangle;

// A cell's code (cell_mesh.h: bit 0 = first triangle made, bit 1 = second, bit 2 = diagonal a-d,
// else b-c; 0 for a cell with no triangle). Every test is computed and combined with & and |, with
// no branch or select, so the row loop vectorises (branchless.h says why a select would stop it).
template <typename T>
inline std::int32_t cellCode(T a, T b, T c, T d, T row, T column, T diagonal) {
  const bool ab = connected(a, b, row), cd = connected(c, d, row);
  const bool ac = connected(a, c, column), bd = connected(b, d, column);
  const bool ad = connected(a, d, diagonal), bc = connected(b, c, diagonal);
  const T diff_ad = std::abs(a - d), diff_bc = std::abs(b - c);
  // A NaN difference (a missing end) loses; with both present the smaller wins, a-d on a tie.
  const bool use_ad = (diff_ad <= diff_bc) | (diff_bc != diff_bc);
  const bool first = ab & ((use_ad & bd & ad) | (!use_ad & ac & bc));
  const bool second = cd & ((use_ad & ac & ad) | (!use_ad & bd & bc));
  return first | second << 1 | (use_ad & (first | second)) << 2;  // 0 when empty
}

// The codes of the cells between rows `top` and `bottom`, in 32-bit lanes (thresholds by value:
// they stay in registers).
GRIDSCAN_ROW_LOOP
void cellCodes(const float* top, const float* bottom, int cells, float row, float column,
               float diagonal, std::int32_t* __restrict code) {
  for (int u = 0; u < cells; ++u)
    code[u] = cellCode(top[u], top[u + 1], bottom[u], bottom[u + 1], row, column, diagonal);
}

// The codes narrowed to a byte each. A pass of its own over a row in L1: storing bytes from the
// cell loop made it fill a 32-byte store from four 8-lane code vectors at once, which spilled
// registers (336 instructions per 32 cells, 24% slower than the two passes, measured).
GRIDSCAN_ROW_LOOP
void narrow(const std::int32_t* code, int cells, std::uint8_t* __restrict out) {
  for (int u = 0; u < cells; ++u) out[u] = std::uint8_t(code[u]);
}

}  // namespace

void triangulate(const DepthPatch& patch, CellMesh& mesh, const ConnectivityOptions& options,
                 int threads) {
  const EdgeThresholds t(patch.camera().intrinsics(), options);
  if (threads < 0) throw Error("triangulation: threads must not be negative");
  mesh.width = patch.width();
  mesh.height = patch.height();
  const int cells = mesh.cellColumns(), rows = mesh.cellRows();
  // Uninitialised (grid_mesh.h): every code is written below, so a zero-fill would be a second
  // pass over the output. Each row's codes have a fixed place, so bands need no count first.
  mesh.codes.resize(std::size_t(cells) * std::size_t(rows));
  const float* depth = patch.depth().data();
  std::uint8_t* codes = mesh.codes.data();
  const std::ptrdiff_t w = patch.width();
  detail::forRowBands(rows, threads, [&](int v_begin, int v_end) {
    std::vector<std::int32_t> row_codes(static_cast<std::size_t>(cells));
    for (int v = v_begin; v < v_end; ++v) {
      cellCodes(depth + v * w, depth + (v + 1) * w, cells, t.row, t.column, t.diagonal,
                row_codes.data());
      narrow(row_codes.data(), cells, codes + std::ptrdiff_t(v) * cells);
    }
  });
}

CellMesh triangulate(const DepthPatch& patch, const ConnectivityOptions& options, int threads) {
  CellMesh mesh;
  triangulate(patch, mesh, options, threads);
  return mesh;
}

template <GridSurface S>
GridMesh triangulate(const S& surface, const ConnectivityOptions& options) {
  using T = typename S::Scalar;
  const EdgeThresholds t(surface.camera().intrinsics(), options);
  const int w = surface.width(), h = surface.height();
  auto depth = [&](int u, int v) {
    return surface.valid(u, v) ? T(surface.point(u, v).z()) : std::numeric_limits<T>::quiet_NaN();
  };
  GridMesh mesh{w, h, {}};
  for (int v = 0; v + 1 < h; ++v)
    for (int u = 0; u + 1 < w; ++u) {
      const std::int32_t code = cellCode(depth(u, v), depth(u + 1, v), depth(u, v + 1),
                                         depth(u + 1, v + 1), T(t.row), T(t.column), T(t.diagonal));
      // The triangles spelled out here, apart from expand()'s tables, so that tests check those.
      const std::uint32_t a = std::uint32_t(v) * std::uint32_t(w) + std::uint32_t(u), b = a + 1,
                          c = a + std::uint32_t(w), d = c + 1;
      const bool ad = code & kDiagonalAD;
      if (code & kFirstTriangle)
        mesh.triangles.push_back(ad ? Triangle{a, d, b} : Triangle{a, c, b});
      if (code & kSecondTriangle)
        mesh.triangles.push_back(ad ? Triangle{a, c, d} : Triangle{b, c, d});
    }
  return mesh;
}

template GridMesh triangulate(const PointArray&, const ConnectivityOptions&);
template GridMesh triangulate(const PointerArray&, const ConnectivityOptions&);
template GridMesh triangulate(const DepthArray&, const ConnectivityOptions&);
template GridMesh triangulate(const DepthPatch&, const ConnectivityOptions&);

}  // namespace gridscan
