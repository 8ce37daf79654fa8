#include "pipeline/merge/overlap_removal.h"

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>

#include "pipeline/core/error.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/geometry/normals.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/internal/row_bands.h"
#include "pipeline/merge/internal/normal_smoothing.h"
#include "pipeline/merge/internal/triangle_crossing.h"

namespace gridscan {
namespace {

// What the matching reads of one patch, made once from its input data.
struct PatchView {
  const DepthPatch* patch = nullptr;
  NormalMap normals;   // smoothed (normal_smoothing.h)
  Grid<float> weight;  // (B cos theta)^2, 0 without a normal; NaN where there is no point
  CellMesh cells;
  Grid<std::uint8_t> yields;  // step 1: another patch measures the point better
  // Set once the views are in place: it points at their members.
  std::optional<detail::CrossedSurface> surface;
};

// Half the side of the square that normals and weights are averaged over: a mean over 81
// points scatters 9 times less than one, and a spot's owner chosen on per-point weights scattered
// between two patches over a wide band, pixel by pixel, leaving neither a triangle there.
constexpr int kSmoothingRadius = 4;

PatchView viewOf(const DepthPatch& patch, const OverlapOptions& options) {
  PatchView view;
  view.patch = &patch;
  view.normals = detail::smoothNormals(pointNormals(patch, options.connectivity, options.threads),
                                       kSmoothingRadius);
  triangulate(patch, view.cells, options.connectivity, options.threads);
  view.weight = Grid<float>(patch.width(), patch.height());
  view.yields = Grid<std::uint8_t>(patch.width(), patch.height());
  const Grid<float>* confidence = patch.confidence();
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      float w = std::numeric_limits<float>::quiet_NaN();
      if (patch.valid(u, v)) {
        const Eigen::Vector3f ray = patch.camera().ray(u, v).normalized();
        const float cos_theta = view.normals.valid(u, v) ? -view.normals(u, v).dot(ray) : 0.0f;
        const float b = confidence ? (*confidence)(u, v) : 1.0f;
        w = std::isfinite(b) ? b * b * cos_theta * cos_theta : 0.0f;
      }
      view.weight(u, v) = w;
      view.yields(u, v) = 0;
    }
  detail::boxMean(view.weight, view.normals, kSmoothingRadius);
  return view;
}

// Whether i's measurement beats j's point. Where two patches see a surface alike (a turntable's
// table, every view at one elevation) their weights are equal but for rounding, and a plain
// comparison would scatter the spot between them pixel by pixel, leaving neither a triangle. So
// weights are compared in steps of a factor 2^(1/4), and within a step the earlier patch wins: a
// total order still (a factor of tolerance without the steps would not be transitive, and three
// patches could each beat the next and all keep the spot).
int weightStep(float weight) {
  return weight > 0 ? int(std::floor(4 * std::log2(weight))) : std::numeric_limits<int>::min();
}
bool beats(float weight_i, std::size_t i, float weight_j, std::size_t j) {
  const int step_i = weightStep(weight_i), step_j = weightStep(weight_j);
  return step_i > step_j || (step_i == step_j && i < j);
}

// Patch i's measurement along one ray of patch j.
struct Hit {
  float depth = 0;            // along j's ray, as j's depth
  float weight = 0;           // i's weight there, interpolated over the triangle
  bool vertex_stays = false;  // some vertex of the triangle does not yield (step 1)
};

// Runs visit(i, hit) for every other patch i that measures pixel (u, v) of patch j.
template <typename Visit>
void forEachHit(std::span<const PatchView> views, std::span<const detail::RelativeFrame> to,
                std::size_t j, int u, int v, const detail::SameSpot& spot, Visit&& visit) {
  const PatchView& source = views[j];
  const DepthPatch& patch = *source.patch;
  const float z = patch.depth()(u, v);
  const Eigen::Vector3f ray = patch.camera().ray(u, v);
  const Eigen::Vector3f normal = source.normals(u, v);
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (i == j) continue;
    const PatchView& target = views[i];
    detail::Crossing crossing;
    if (!detail::crossSurface(*target.surface, to[i].translation, to[i].rotation * ray, z,
                              to[i].rotation * normal, spot, crossing))
      continue;
    Hit hit;
    hit.depth = crossing.depth;
    for (int k = 0; k < 3; ++k) {
      const auto vertex = std::size_t(crossing.vertex[k]);
      hit.weight += crossing.barycentric[k] * target.weight[vertex];
      hit.vertex_stays = hit.vertex_stays || !target.yields[vertex];
    }
    visit(i, hit);
  }
}

}  // namespace

OverlapReport removeOverlaps(std::span<DepthPatch> patches, const OverlapOptions& options) {
  const detail::SameSpot spot =
      detail::sameSpot("overlap removal", options.max_distance, options.max_normal_angle_deg,
                       options.connectivity, options.threads);
  const std::size_t count = patches.size();
  std::vector<PatchView> views;
  views.reserve(count);
  for (const DepthPatch& patch : patches) views.push_back(viewOf(patch, options));
  for (PatchView& view : views) view.surface.emplace(*view.patch, view.normals, view.cells);

  // relatives[j][i]: patch j's frame in patch i's.
  std::vector<std::vector<detail::RelativeFrame>> relatives(
      count, std::vector<detail::RelativeFrame>(count));
  for (std::size_t j = 0; j < count; ++j)
    for (std::size_t i = 0; i < count; ++i)
      if (i != j) relatives[j][i] = detail::relativeFrame(patches[j], patches[i]);

  // Step 1, on every patch before any changes.
  for (std::size_t j = 0; j < count; ++j) {
    PatchView& source = views[j];
    const DepthPatch& patch = *source.patch;
    detail::forRowBands(patch.height(), options.threads, [&](int v_begin, int v_end) {
      for (int v = v_begin; v < v_end; ++v)
        for (int u = 0; u < patch.width(); ++u) {
          if (!patch.valid(u, v)) continue;
          const float weight = source.weight(u, v);
          bool yields = false;
          forEachHit(views, relatives[j], j, u, v, spot, [&](std::size_t i, const Hit& hit) {
            yields = yields || beats(hit.weight, i, weight, j);
          });
          source.yields(u, v) = yields;
        }
    });
    if (options.progress) options.progress(j + 1, 2 * count);
  }

  // Steps 2 and 3 into new depth grids, applied once every patch is done, so that each patch
  // reads the others' input depths.
  OverlapReport report;
  report.patches.resize(count);
  std::vector<Grid<float>> result(count);
  for (std::size_t j = 0; j < count; ++j) {
    const PatchView& source = views[j];
    const DepthPatch& patch = *source.patch;
    const int w = patch.width(), h = patch.height();
    result[j] = Grid<float>(w, h);
    std::vector<OverlapPatchCounts> row_counts(static_cast<std::size_t>(h));
    auto met = std::make_unique<std::atomic<bool>[]>(count);
    detail::forRowBands(h, options.threads, [&](int v_begin, int v_end) {
      for (int v = v_begin; v < v_end; ++v) {
        OverlapPatchCounts& counts = row_counts[std::size_t(v)];
        for (int u = 0; u < w; ++u) {
          const float z = patch.depth()(u, v);
          if (std::isnan(z)) {
            result[j](u, v) = z;
            continue;
          }
          ++counts.points;
          const float weight = source.weight(u, v);
          double sum_w = weight, sum_wz = double(weight) * z;
          bool covered = false;
          forEachHit(views, relatives[j], j, u, v, spot, [&](std::size_t i, const Hit& hit) {
            met[i].store(true, std::memory_order_relaxed);
            sum_w += hit.weight;
            sum_wz += double(hit.weight) * hit.depth;
            if (beats(hit.weight, i, weight, j)) covered = covered || hit.vertex_stays;
          });
          const bool masked = source.yields(u, v) && covered;
          // A point without a normal was matched without the normal test: it may yield, but
          // takes no other depth.
          const bool lone = std::isnan(source.normals.x(u, v));
          counts.masked += masked;
          counts.averaged += !masked && !lone && sum_w > weight;
          result[j](u, v) = masked                 ? std::numeric_limits<float>::quiet_NaN()
                            : lone || !(sum_w > 0) ? z
                                                   : float(sum_wz / sum_w);
        }
      }
    });
    for (const OverlapPatchCounts& c : row_counts) {
      report.patches[j].points += c.points;
      report.patches[j].masked += c.masked;
      report.patches[j].averaged += c.averaged;
    }
    for (std::size_t i = 0; i < count; ++i) report.overlapping_pairs += met[i].load();
    if (options.progress) options.progress(count + j + 1, 2 * count);
  }
  for (std::size_t j = 0; j < count; ++j) patches[j].depth() = std::move(result[j]);
  return report;
}

}  // namespace gridscan
