// CellMesh: a grid triangulation as one byte per 2x2 cell of pixels (paper 4.1: a grid needs no
// stored topology). Cell (u, v), for u < width - 1 and v < height - 1, has the corners
//
//     a b        a = (u, v)      b = (u + 1, v)
//     c d        c = (u, v + 1)  d = (u + 1, v + 1)
//
// and its code says which of its two triangles exist and which diagonal they share:
//
//   bit 0 (kFirstTriangle)   the first triangle: (a, d, b) on diagonal a-d, (a, c, b) on b-c
//   bit 1 (kSecondTriangle)  the second triangle: (a, c, d) on diagonal a-d, (b, c, d) on b-c
//   bit 2 (kDiagonalAD)      diagonal a-d, else b-c; set only in a cell with a triangle
//
// so an empty cell is 0 and a code is below 8. Triangles are counter-clockwise seen from the
// camera. expand() turns the codes into a GridMesh index list, and forEachTriangle() visits the
// same triangles one at a time, in the same order: row by row, cell by cell, first triangle first.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "pipeline/geometry/grid_mesh.h"

namespace gridscan {

inline constexpr std::uint8_t kFirstTriangle = 1;
inline constexpr std::uint8_t kSecondTriangle = 2;
inline constexpr std::uint8_t kDiagonalAD = 4;

struct CellMesh {
  // Uninitialised on resize (grid_mesh.h): triangulate writes every code.
  using Codes = std::vector<std::uint8_t, UninitialisedAllocator<std::uint8_t>>;

  int width = 0;  // of the patch, in pixels: (width - 1) x (height - 1) cells
  int height = 0;
  Codes codes;  // cell (u, v) at v * (width - 1) + u; empty when the patch is under 2x2

  int cellColumns() const { return width > 1 && height > 1 ? width - 1 : 0; }
  int cellRows() const { return width > 1 && height > 1 ? height - 1 : 0; }
};

// Throws gridscan::Error unless `mesh` has one code per cell of its width and height, each below 8
// and with kDiagonalAD only beside a triangle; `what` begins the message.
void requireValidCodes(const CellMesh& mesh, const char* what);

// How many triangles the codes make.
std::size_t triangleCount(const CellMesh& mesh);

// The index list of the codes (pixel indices v * width + u, in the order above), into `mesh`
// reusing its storage; rows split into `threads` bands (0 = one per hardware thread), the list the
// same for any count. Throws gridscan::Error on invalid codes or a negative thread count.
void expand(const CellMesh& cells, GridMesh& mesh, int threads = 1);
GridMesh expand(const CellMesh& cells, int threads = 1);

// Calls visit(GridMesh::Triangle) for each triangle, in the order of expand(), without an index
// list: for consumers that take triangles one at a time. Codes must be valid (requireValidCodes).
template <typename Visit>
void forEachTriangle(const CellMesh& mesh, Visit&& visit) {
  const int cells = mesh.cellColumns(), rows = mesh.cellRows();
  const auto w = std::uint32_t(mesh.width);
  const std::uint8_t* code = mesh.codes.data();
  for (int v = 0; v < rows; ++v, code += cells) {
    const std::uint32_t row_start = std::uint32_t(v) * w;
    int u = 0;
    while (u < cells) {
      // Eight empty cells at a time: the background comes in long runs.
      if (u + 8 <= cells) {
        std::uint64_t eight;
        std::memcpy(&eight, code + u, sizeof eight);
        if (eight == 0) {
          u += 8;
          continue;
        }
      }
      const unsigned c = code[u];
      const std::uint32_t a = row_start + std::uint32_t(u), b = a + 1, cc = a + w, d = cc + 1;
      if (c & kDiagonalAD) {
        if (c & kFirstTriangle) visit(GridMesh::Triangle{a, d, b});
        if (c & kSecondTriangle) visit(GridMesh::Triangle{a, cc, d});
      } else {
        if (c & kFirstTriangle) visit(GridMesh::Triangle{a, cc, b});
        if (c & kSecondTriangle) visit(GridMesh::Triangle{b, cc, d});
      }
      ++u;
    }
  }
}

}  // namespace gridscan
