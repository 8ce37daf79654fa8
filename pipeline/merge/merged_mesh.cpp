#include "pipeline/merge/merged_mesh.h"

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/core/pose.h"
#include "pipeline/geometry/normals.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/internal/row_bands.h"
#include "pipeline/merge/internal/seam_stitching.h"
#include "pipeline/merge/internal/triangle_crossing.h"

namespace gridscan {
namespace {

// A triangle's centroid and unit normal (towards its camera) in its camera's frame.
struct Centroid {
  Eigen::Vector3f point;
  Eigen::Vector3f normal;
};

Centroid centroidOf(const DepthPatch& patch, const std::array<std::int32_t, 3>& pixels) {
  Eigen::Vector3f p[3];
  for (int k = 0; k < 3; ++k) p[k] = detail::pixelPoint(patch, pixels[k]);
  Eigen::Vector3f normal = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
  if (normal.dot(p[0]) > 0) normal = -normal;
  return {(p[0] + p[1] + p[2]) / 3, normal};
}

// Whether the centroid `c` of a triangle of a patch whose frame is `rel` in `target`'s crosses a
// triangle of `target`, and which.
bool centroidCrosses(const Centroid& c, const detail::RelativeFrame& rel,
                     const detail::CrossedSurface& target, const detail::SameSpot& spot,
                     detail::Crossing& crossing) {
  return detail::crossSurface(target, rel.translation, rel.rotation * (c.point / c.point.z()),
                              c.point.z(), rel.rotation * c.normal, spot, crossing);
}

void clearTriangle(std::uint8_t& code, std::uint8_t bit) {
  code &= std::uint8_t(~bit);
  if (!(code & (kFirstTriangle | kSecondTriangle))) code = 0;
}

// Calls visit(u, v, bit) for every triangle of `cells` in rows [v_begin, v_end).
template <typename Visit>
void forTrianglesInRows(const CellMesh& cells, int v_begin, int v_end, Visit&& visit) {
  const int columns = cells.cellColumns();
  for (int v = v_begin; v < v_end; ++v)
    for (int u = 0; u < columns; ++u) {
      const std::uint8_t code = cells.codes[std::size_t(v) * std::size_t(columns) + u];
      if (code & kFirstTriangle) visit(u, v, kFirstTriangle);
      if (code & kSecondTriangle) visit(u, v, kSecondTriangle);
    }
}

}  // namespace

MergedMesh mergePatches(std::span<const DepthPatch> patches, const MergeOptions& options) {
  detail::SameSpot spot =
      detail::sameSpot("merge", options.max_distance, 180, options.connectivity, options.threads);
  spot.vertex_normals = false;
  if (!(options.seam_reach > 0) || !std::isfinite(options.seam_reach))
    throw Error("merge: seam_reach must be a positive number of edge lengths");
  const std::size_t count = patches.size();
  MergedMesh merged;
  merged.patches.resize(count);
  std::vector<NormalMap> normals(count);
  std::size_t grid_triangles = 0;
  for (std::size_t j = 0; j < count; ++j) {
    triangulate(patches[j], merged.patches[j], options.connectivity, options.threads);
    pointNormals(patches[j], normals[j], options.connectivity, options.threads);
    grid_triangles += triangleCount(merged.patches[j]);
  }
  std::vector<detail::CrossedSurface> surfaces;
  for (std::size_t i = 0; i < count; ++i)
    surfaces.emplace_back(patches[i], normals[i], merged.patches[i]);

  // Patch by patch, against the earlier patches' kept triangles, which are final.
  if (options.progress && count > 0) options.progress(1, count);
  for (std::size_t j = 1; j < count; ++j) {
    CellMesh& cells = merged.patches[j];
    const DepthPatch& patch = patches[j];
    const int w = patch.width(), columns = cells.cellColumns();
    std::vector<detail::RelativeFrame> to_earlier(j), from_earlier(j);
    for (std::size_t i = 0; i < j; ++i) {
      to_earlier[i] = detail::relativeFrame(patch, patches[i]);
      from_earlier[i] = detail::relativeFrame(patches[i], patch);
    }
    // Its triangles whose centroids cross an earlier patch's: each row band clears its own cells.
    detail::forRowBands(cells.cellRows(), options.threads, [&](int v_begin, int v_end) {
      forTrianglesInRows(cells, v_begin, v_end, [&](int u, int v, std::uint8_t bit) {
        std::uint8_t& code = cells.codes[std::size_t(v) * std::size_t(columns) + u];
        const Centroid c = centroidOf(patch, detail::cellTriangle(code, bit, u, v, w));
        detail::Crossing crossing;
        for (std::size_t i = 0; i < j; ++i)
          if (centroidCrosses(c, to_earlier[i], surfaces[i], spot, crossing)) {
            clearTriangle(code, bit);
            return;
          }
      });
    });
    // Its triangles that an earlier patch's centroids cross: found in bands, cleared after.
    for (std::size_t i = 0; i < j; ++i) {
      const CellMesh& earlier = merged.patches[i];
      const int earlier_rows = earlier.cellRows();
      // Per row of the earlier patch, so that bands never share one.
      std::vector<std::vector<std::pair<std::int32_t, std::uint8_t>>> crossed(
          static_cast<std::size_t>(earlier_rows));
      detail::forRowBands(earlier_rows, options.threads, [&](int v_begin, int v_end) {
        forTrianglesInRows(earlier, v_begin, v_end, [&](int u, int v, std::uint8_t bit) {
          const std::uint8_t code =
              earlier.codes[std::size_t(v) * std::size_t(earlier.cellColumns()) + u];
          const Centroid c =
              centroidOf(patches[i], detail::cellTriangle(code, bit, u, v, patches[i].width()));
          detail::Crossing crossing;
          if (centroidCrosses(c, from_earlier[i], surfaces[j], spot, crossing))
            crossed[std::size_t(v)].emplace_back(crossing.cell, crossing.triangle);
        });
      });
      for (const auto& row : crossed)
        for (const auto& [cell, bit] : row) clearTriangle(cells.codes[std::size_t(cell)], bit);
    }
    if (options.progress) options.progress(j + 1, count);
  }

  if (options.stitch)
    merged.seams = detail::stitchSeams(patches, merged.patches, options.seam_reach,
                                       options.max_distance, options.threads);

  for (std::size_t j = 0; j < count; ++j) {
    const CellMesh& cells = merged.patches[j];
    Grid<std::uint8_t> used(patches[j].width(), patches[j].height(), 0);
    forEachTriangle(cells, [&](const GridMesh::Triangle& t) {
      ++merged.triangles;
      used[t[0]] = used[t[1]] = used[t[2]] = 1;
    });
    for (std::size_t k = 0; k < used.size(); ++k) merged.vertices += used[k];
  }
  merged.dropped = grid_triangles - merged.triangles;
  merged.triangles += merged.seams.size();
  return merged;
}

}  // namespace gridscan
