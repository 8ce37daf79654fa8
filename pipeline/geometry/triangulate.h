// Triangulation of a grid patch (paper 4.1, Fig. 12): each 2x2 cell of pixels
//
//     a b        a = (u, v)      b = (u + 1, v)
//     c d        c = (u, v + 1)  d = (u + 1, v + 1)
//
// is split along the diagonal whose ends differ less in depth (a-d on a tie), giving the triangles
// (a, d, b) and (a, c, d), or (a, c, b) and (b, c, d). A triangle is made only when all three of
// its edges are connected (connectivity.h); the other diagonal is never tried.
// docs/grid-algorithms.md lists the cases.
//
// Triangles are counter-clockwise seen from the camera (their normal, by the right-hand rule,
// points towards it). The fast path writes one code per cell (cell_mesh.h: which triangles, which
// diagonal); expand() turns the codes into the index list, row by row, cell by cell, first
// triangle first. The GridSurface template below is the definition the codes are tested against.
#pragma once

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/representations.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/geometry/connectivity.h"
#include "pipeline/geometry/grid_mesh.h"

namespace gridscan {

// The cell codes of `patch`, its rows split into `threads` bands run in parallel (0 = one per
// hardware thread); the codes are the same for any count. Throws gridscan::Error on invalid options
// or a negative thread count.
CellMesh triangulate(const DepthPatch& patch, const ConnectivityOptions& options = {},
                     int threads = 1);

// The same into `mesh`, reusing its storage: after the first patch of a stream, no allocation.
void triangulate(const DepthPatch& patch, CellMesh& mesh, const ConnectivityOptions& options = {},
                 int threads = 1);

// The same rule through the GridSurface interface (depth = point(u, v).z()), for the paper's other
// representations. Instantiated for PointArray, PointerArray, DepthArray and DepthPatch (call it as
// triangulate<DepthPatch>(patch) to run this reference path on a patch); it gives the index list
// that expand() makes of the fast overload's codes, at a fraction of its speed.
template <GridSurface S>
GridMesh triangulate(const S& surface, const ConnectivityOptions& options = {});

}  // namespace gridscan
