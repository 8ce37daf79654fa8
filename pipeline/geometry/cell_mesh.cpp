#include "pipeline/geometry/cell_mesh.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <string>
#include <utility>

#include "pipeline/core/error.h"
#include "pipeline/internal/branchless.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

using Triangle = GridMesh::Triangle;

// For each code, its triangles packed to the front as vertex offsets from pixel a (b = 1, c = W,
// d = W + 1), padded to 8 values so one fixed-size store emits a cell; and how many triangles.
struct CellTable {
  std::array<std::array<std::uint32_t, 8>, 8> offsets{};
  std::array<std::uint8_t, 8> count{};

  explicit CellTable(std::uint32_t w) {
    for (unsigned code = 0; code < 8; ++code) {
      const bool ad = code & kDiagonalAD;
      const Triangle first = ad ? Triangle{0, w + 1, 1} : Triangle{0, w, 1};
      const Triangle second = ad ? Triangle{0, w, w + 1} : Triangle{1, w, w + 1};
      unsigned n = 0;
      for (const auto& [made, tri] :
           {std::pair{code & kFirstTriangle, first}, std::pair{code & kSecondTriangle, second}})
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

// How many triangles a row of codes makes: where the next row's triangles start.
GRIDSCAN_ROW_LOOP
std::uint32_t rowTriangles(const std::uint8_t* code, int cells) {
  std::uint32_t n = 0;
  for (int u = 0; u < cells; ++u) n += std::uint32_t((code[u] & 1) + (code[u] >> 1 & 1));
  return n;
}

// Writes the triangles of one row of cells, whose first pixel a is `row_start`, to `out` and
// returns their count. Each pair of cells stores its 16 table values in one go and advances by its
// count, so `out` needs 16 values of slack; empty pairs are skipped.
GRIDSCAN_ROW_LOOP
std::size_t emitRow(const std::uint8_t* code, int cells, std::uint32_t row_start,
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
    const unsigned c = code[u];
    Values values;
    std::memcpy(&values, cell.offsets[c].data(), sizeof values);
    values += row_start + std::uint32_t(u);
    std::memcpy(out + n * sizeof(Triangle), &values, sizeof values);
    n += cell.count[c];
  }
  return n;
}

}  // namespace

void requireValidCodes(const CellMesh& mesh, const char* what) {
  const std::size_t cells = std::size_t(mesh.cellColumns()) * std::size_t(mesh.cellRows());
  if (mesh.width < 0 || mesh.height < 0 || mesh.codes.size() != cells)
    throw Error(std::string(what) + ": " + std::to_string(mesh.codes.size()) +
                " cell codes for a " + std::to_string(mesh.width) + "x" +
                std::to_string(mesh.height) + " patch, which has " + std::to_string(cells) +
                " cells");
  // One branch-free pass: a code of 8 or more, or a diagonal bit alone (4), is wrong.
  unsigned bad = 0;
  for (const std::uint8_t c : mesh.codes) bad |= unsigned(c >= 8) | unsigned(c == kDiagonalAD);
  if (bad)
    for (std::size_t i = 0; i < cells; ++i)
      if (mesh.codes[i] >= 8 || mesh.codes[i] == kDiagonalAD)
        throw Error(std::string(what) + ": cell (" +
                    std::to_string(i % std::size_t(mesh.cellColumns())) + ", " +
                    std::to_string(i / std::size_t(mesh.cellColumns())) + ") has the code " +
                    std::to_string(mesh.codes[i]) + ", not one a triangulation makes");
}

std::size_t triangleCount(const CellMesh& mesh) {
  // In chunks whose count fits rowTriangles' 32-bit sum.
  constexpr std::size_t kChunk = std::size_t(1) << 30;
  std::size_t n = 0;
  for (std::size_t i = 0; i < mesh.codes.size(); i += kChunk)
    n += rowTriangles(mesh.codes.data() + i, int(std::min(kChunk, mesh.codes.size() - i)));
  return n;
}

void expand(const CellMesh& cells, GridMesh& mesh, int threads) {
  requireValidCodes(cells, "cell mesh expansion");
  if (threads < 0) throw Error("cell mesh expansion: threads must not be negative");
  const int columns = cells.cellColumns(), rows = cells.cellRows();
  mesh.width = cells.width;
  mesh.height = cells.height;
  mesh.triangles.clear();
  if (rows == 0) return;
  const std::uint8_t* codes = cells.codes.data();
  auto row = [&](int v) { return codes + std::ptrdiff_t(v) * columns; };

  // Each band must know where its first row goes: the counts of the rows above it, a byte per
  // cell read once more (the triangles it saves counting are 12 bytes each).
  const int bands = detail::bandCount(rows, threads);
  std::vector<std::size_t> row_start(std::size_t(rows) + 1);
  detail::forRowBands(rows, bands, [&](int v_begin, int v_end) {
    for (int v = v_begin; v < v_end; ++v)
      row_start[std::size_t(v) + 1] = rowTriangles(row(v), columns);
  });
  for (std::size_t v = 1; v < row_start.size(); ++v) row_start[v] += row_start[v - 1];
  if (row_start.back() == 0) return;  // no list to copy rows into (its data() may be null)
  // Sized to the count, uninitialised (grid_mesh.h): each row's triangles are copied in once.
  mesh.triangles.resize(row_start.back());
  Triangle* const out = mesh.triangles.data();

  const CellTable table{std::uint32_t(cells.width)};
  const PairTable pairs(table);
  detail::forRowBands(rows, bands, [&](int v_begin, int v_end) {
    // One row's triangles, built here with slack for the last 16-value store, then copied whole:
    // the overlapping stores, half of them split across cache lines, stay in L1, and the mesh gets
    // one straight copy (measured 10 to 30% faster than the same stores straight into the mesh).
    std::vector<Triangle> staged(2 * std::size_t(columns) + 6);
    for (int v = v_begin; v < v_end; ++v) {
      const std::size_t made =
          emitRow(row(v), columns, std::uint32_t(v) * std::uint32_t(cells.width), table, pairs,
                  reinterpret_cast<unsigned char*>(staged.data()));
      std::memcpy(out + row_start[std::size_t(v)], staged.data(), made * sizeof(Triangle));
    }
  });
}

GridMesh expand(const CellMesh& cells, int threads) {
  GridMesh mesh;
  expand(cells, mesh, threads);
  return mesh;
}

}  // namespace gridscan
