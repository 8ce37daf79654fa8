#include "pipeline/geometry/triangulate.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/internal/branchless.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

using Triangle = GridMesh::Triangle;

// A cell's code: bit 0 = first triangle made, bit 1 = second, bit 2 = diagonal a-d (else b-c); 0
// for a cell with no triangle. Every test is computed and combined with & and |, with no branch or
// select, so the row loop vectorises (branchless.h says why a select would stop it).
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

// For each code, its triangles packed to the front as vertex offsets from pixel a (b = 1, c = W,
// d = W + 1), padded to 8 values so one fixed-size store emits a cell; and how many triangles.
struct CellTable {
  std::array<std::array<std::uint32_t, 8>, 8> offsets{};
  std::array<std::uint8_t, 8> count{};

  explicit CellTable(std::uint32_t w) {
    for (unsigned code = 0; code < 8; ++code) {
      const bool ad = code & 4;
      const Triangle first = ad ? Triangle{0, w + 1, 1} : Triangle{0, w, 1};
      const Triangle second = ad ? Triangle{0, w, w + 1} : Triangle{1, w, w + 1};
      unsigned n = 0;
      for (const auto& [made, tri] : {std::pair{code & 1, first}, std::pair{code & 2, second}})
        if (made) {
          for (int k = 0; k < 3; ++k) offsets[code][3 * n + k] = tri[k];
          ++n;
        }
      count[code] = std::uint8_t(n);
    }
  }
};

// Two neighbouring cells at once: codes c0 | c1 << 3 index both cells' triangles packed together
// (the second cell's offsets one pixel on), padded to 16 values.
struct PairTable {
  std::array<std::array<std::uint32_t, 16>, 64> offsets{};
  std::array<std::uint8_t, 64> count{};

  explicit PairTable(const CellTable& cell) {
    for (unsigned pair = 0; pair < 64; ++pair) {
      const unsigned c0 = pair & 7, c1 = pair >> 3, n0 = 3u * cell.count[c0];
      for (unsigned k = 0; k < n0; ++k) offsets[pair][k] = cell.offsets[c0][k];
      for (unsigned k = 0; k < 3u * cell.count[c1]; ++k)
        offsets[pair][n0 + k] = cell.offsets[c1][k] + 1;
      count[pair] = std::uint8_t(cell.count[c0] + cell.count[c1]);
    }
  }
};

// The codes of the cells between rows `top` and `bottom` (thresholds by value: they stay in
// registers).
GRIDSCAN_ROW_LOOP
void cellCodes(const float* top, const float* bottom, int cells, float row, float column,
               float diagonal, std::int32_t* __restrict code) {
  for (int u = 0; u < cells; ++u)
    code[u] = cellCode(top[u], top[u + 1], bottom[u], bottom[u + 1], row, column, diagonal);
}

// How many triangles the cells between rows `top` and `bottom` make: what the threads need to know
// before any can place its rows.
GRIDSCAN_ROW_LOOP
std::uint32_t rowTriangles(const float* top, const float* bottom, int cells, float row,
                           float column, float diagonal) {
  std::uint32_t n = 0;
  for (int u = 0; u < cells; ++u) {
    const std::int32_t c =
        cellCode(top[u], top[u + 1], bottom[u], bottom[u + 1], row, column, diagonal);
    n += std::uint32_t((c & 1) + (c >> 1 & 1));
  }
  return n;
}

// Writes the triangles of one row of cells, whose first pixel a is `row_start`, to `out` and
// returns their count. Each pair of cells stores its 16 table values in one go and advances by its
// count, so `out` needs 16 values of slack; empty pairs are skipped.
GRIDSCAN_ROW_LOOP
std::size_t emitRow(const std::int32_t* code, int cells, std::uint32_t row_start,
                    const CellTable& cell, const PairTable& pair, unsigned char* out) {
  using Values = std::uint32_t __attribute__((vector_size(32)));
  std::size_t n = 0;
  int u = 0;
  for (; u + 1 < cells; u += 2) {
    const unsigned p = unsigned(code[u] | code[u + 1] << 3);
    if (p == 0) continue;  // the background: predictable, it comes in long runs
    Values low, high;
    std::memcpy(&low, pair.offsets[p].data(), sizeof low);
    std::memcpy(&high, pair.offsets[p].data() + 8, sizeof high);
    const std::uint32_t a = row_start + std::uint32_t(u);
    low += a;
    high += a;
    std::memcpy(out + n * sizeof(Triangle), &low, sizeof low);
    std::memcpy(out + n * sizeof(Triangle) + sizeof low, &high, sizeof high);
    n += pair.count[p];
  }
  if (u < cells) {  // an odd cell left over
    const unsigned c = unsigned(code[u]);
    Values values;
    std::memcpy(&values, cell.offsets[c].data(), sizeof values);
    values += row_start + std::uint32_t(u);
    std::memcpy(out + n * sizeof(Triangle), &values, sizeof values);
    n += cell.count[c];
  }
  return n;
}

}  // namespace

void triangulate(const DepthPatch& patch, GridMesh& mesh, const ConnectivityOptions& options,
                 int threads) {
  const EdgeThresholds t(patch.camera().intrinsics(), options);
  if (threads < 0) throw Error("triangulation: threads must not be negative");
  const int w = patch.width(), h = patch.height();
  mesh.width = w;
  mesh.height = h;
  mesh.triangles.clear();
  if (w < 2 || h < 2) return;
  const int cells = w - 1, rows = h - 1;
  // Sized to the bound on the count, uninitialised (grid_mesh.h), so no zero-fill: each row's
  // triangles are copied in once made, and pages past the last are never touched.
  mesh.triangles.resize(2 * std::size_t(cells) * std::size_t(rows));
  Triangle* const out = mesh.triangles.data();

  const CellTable table{std::uint32_t(w)};
  const PairTable pairs(table);
  const float* depth = patch.depth().data();
  auto top = [&](int v) { return depth + std::ptrdiff_t(v) * w; };

  // With several bands, each must know where its first row goes: a first pass counts the
  // triangles of every row above the last band (split over the same threads), then each band
  // writes its rows from the sum of the counts above it.
  const int bands = detail::bandCount(rows, threads);
  const int last_band = detail::bandBegin(rows, bands, bands - 1);
  std::vector<std::size_t> row_start(std::size_t(last_band) + 1);
  detail::forRowBands(last_band, bands, [&](int v_begin, int v_end) {
    for (int v = v_begin; v < v_end; ++v)
      row_start[std::size_t(v) + 1] =
          rowTriangles(top(v), top(v + 1), cells, t.row, t.column, t.diagonal);
  });
  for (std::size_t v = 1; v < row_start.size(); ++v) row_start[v] += row_start[v - 1];

  std::size_t count = 0;  // set by the last band, which ends the mesh
  detail::forRowBands(rows, bands, [&](int v_begin, int v_end) {
    std::vector<std::int32_t> codes(static_cast<std::size_t>(cells));
    // One row's triangles, built here with slack for the last 16-value store, then copied whole:
    // the overlapping stores, half of them split across cache lines, stay in L1, and the mesh gets
    // one straight copy (measured 10 to 30% faster than the same stores straight into the mesh).
    std::vector<Triangle> staged(2 * std::size_t(cells) + 6);
    std::size_t n = row_start[std::size_t(v_begin)];
    for (int v = v_begin; v < v_end; ++v) {
      cellCodes(top(v), top(v + 1), cells, t.row, t.column, t.diagonal, codes.data());
      const std::size_t made =
          emitRow(codes.data(), cells, std::uint32_t(v) * std::uint32_t(w), table, pairs,
                  reinterpret_cast<unsigned char*>(staged.data()));
      std::memcpy(out + n, staged.data(), made * sizeof(Triangle));
      n += made;
    }
    if (v_end == rows) count = n;
  });
  mesh.triangles.resize(count);
}

GridMesh triangulate(const DepthPatch& patch, const ConnectivityOptions& options, int threads) {
  GridMesh mesh;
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
  if (w < 2 || h < 2) return mesh;
  const CellTable table{std::uint32_t(w)};
  for (int v = 0; v + 1 < h; ++v)
    for (int u = 0; u + 1 < w; ++u) {
      const unsigned c = cellCode(depth(u, v), depth(u + 1, v), depth(u, v + 1),
                                  depth(u + 1, v + 1), T(t.row), T(t.column), T(t.diagonal));
      const std::uint32_t a = std::uint32_t(v) * std::uint32_t(w) + std::uint32_t(u);
      for (unsigned i = 0; i < table.count[c]; ++i)
        mesh.triangles.push_back({a + table.offsets[c][3 * i], a + table.offsets[c][3 * i + 1],
                                  a + table.offsets[c][3 * i + 2]});
    }
  return mesh;
}

template GridMesh triangulate(const PointArray&, const ConnectivityOptions&);
template GridMesh triangulate(const PointerArray&, const ConnectivityOptions&);
template GridMesh triangulate(const DepthArray&, const ConnectivityOptions&);
template GridMesh triangulate(const DepthPatch&, const ConnectivityOptions&);

}  // namespace gridscan
