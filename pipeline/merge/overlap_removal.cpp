#include "pipeline/merge/overlap_removal.h"

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>

#include "pipeline/core/error.h"
#include "pipeline/geometry/cell_mesh.h"
#include "pipeline/geometry/normals.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

void validate(const OverlapOptions& options) {
  if (!(options.max_distance > 0) || !std::isfinite(options.max_distance))
    throw Error("overlap removal: max_distance must be a positive number of mm");
  if (!(options.max_normal_angle_deg >= 0 && options.max_normal_angle_deg <= 180))
    throw Error("overlap removal: max_normal_angle_deg must be 0 to 180");
  if (!(options.connectivity.max_slope > 0))
    throw Error("overlap removal: connectivity max_slope must be a positive number");
  if (options.threads < 0) throw Error("overlap removal: threads must not be negative");
}

// What the matching reads of one patch, made once from its input data.
struct PatchView {
  const DepthPatch* patch = nullptr;
  NormalMap normals;
  Grid<float> weight;  // (B cos theta)^2, 0 without a normal; NaN where there is no point
  CellMesh cells;
  Grid<std::uint8_t> yields;  // step 1: another patch measures the point better
};

PatchView viewOf(const DepthPatch& patch, const OverlapOptions& options) {
  PatchView view;
  view.patch = &patch;
  pointNormals(patch, view.normals, options.connectivity, options.threads);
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
  return view;
}

// Patch j's camera frame seen from patch i's: a point and a ray direction of j in i's frame.
struct Relative {
  Eigen::Matrix3f rotation;
  Eigen::Vector3f translation;  // j's camera centre in i's frame
};

Relative relative(const DepthPatch& j, const DepthPatch& i) {
  const Pose j_to_i = i.pose().inverse() * j.pose();
  return {j_to_i.rotation.cast<float>(), j_to_i.translation.cast<float>()};
}

// Patch i's measurement along one ray of patch j.
struct Hit {
  float depth = 0;   // along j's ray, as j's depth
  float weight = 0;  // i's weight there, interpolated over the triangle
  std::uint8_t vertex_yields[3] = {1, 1, 1};
};

// The point of p's ray (origin o, direction d with d_z = 1 in j, rotated into i; p = o + z_p d)
// where it crosses the triangle of `target` that p projects into, if that is p's spot (the
// header's rule). `normal` is p's normal in i's frame, NaN when it has none.
bool meet(const PatchView& target, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float z_p,
          const Eigen::Vector3f& normal, float cos_max_angle, float max_distance, Hit& hit) {
  const Eigen::Vector3f p = o + z_p * d;
  if (!(p.z() > 0)) return false;
  const DepthPatch& patch = *target.patch;
  const CameraIntrinsics& in = patch.camera().intrinsics();
  const Eigen::Vector2d n(p.x() / p.z(), p.y() / p.z());
  const Eigen::Vector2d distorted = in.distort(n);
  const double pu = in.fx * distorted.x() + in.cx, pv = in.fy * distorted.y() + in.cy;
  const int w = patch.width(), h = patch.height();
  if (!(pu >= 0 && pu < w - 1 && pv >= 0 && pv < h - 1)) return false;
  const int u0 = int(pu), v0 = int(pv);
  // Far off axis a distortion polynomial turns back and maps points into the image that are not
  // there: the cell's own ray must point where p is.
  if (std::abs(patch.camera().rayX()(u0, v0) - n.x()) * in.fx +
          std::abs(patch.camera().rayY()(u0, v0) - n.y()) * in.fy >
      4)
    return false;
  const std::uint8_t code = target.cells.codes[std::size_t(v0) * std::size_t(w - 1) + u0];
  const double fu = pu - u0, fv = pv - v0;
  // The cell's corners a b / c d as pixel offsets, and which triangle holds (fu, fv).
  const int a = 0, b = 1, c = 2, dd = 3;
  int tri[3];
  bool first;
  if (code & kDiagonalAD) {
    first = fu >= fv;
    if (first)
      tri[0] = a, tri[1] = dd, tri[2] = b;
    else
      tri[0] = a, tri[1] = c, tri[2] = dd;
  } else {
    first = fu + fv <= 1;
    if (first)
      tri[0] = a, tri[1] = c, tri[2] = b;
    else
      tri[0] = b, tri[1] = c, tri[2] = dd;
  }
  if (!(code & (first ? kFirstTriangle : kSecondTriangle))) return false;
  Eigen::Vector3f vertex[3], vertex_normal[3];
  float vertex_weight[3];
  for (int k = 0; k < 3; ++k) {
    const int u = u0 + (tri[k] & 1), v = v0 + (tri[k] >> 1);
    vertex[k] = patch.point(u, v);
    vertex_normal[k] = target.normals(u, v);
    vertex_weight[k] = target.weight(u, v);
    hit.vertex_yields[k] = target.yields(u, v);
  }
  // Moller-Trumbore: o + t d = v0 + b1 e1 + b2 e2.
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
  // p projects into the triangle, but noise on p moves the crossing a little: half a triangle
  // outside is still this triangle's plane, farther is another triangle's business.
  constexpr float kMargin = -0.5f;
  if (!(b0 >= kMargin && b1 >= kMargin && b2 >= kMargin)) return false;
  Eigen::Vector3f face = e1.cross(e2).normalized();
  if (face.dot(vertex[0]) > 0) face = -face;
  if (!(std::abs(t - z_p) * std::abs(d.dot(face)) <= max_distance)) return false;
  if (!std::isnan(normal.x())) {
    if (!(normal.dot(face) >= cos_max_angle)) return false;
    // A triangle across a crease can lie flat to p and still join two faces: its vertices'
    // normals say so.
    for (int k = 0; k < 3; ++k)
      if (vertex_normal[k].dot(normal) < cos_max_angle) return false;
  }
  const float c0 = std::clamp(b0, 0.0f, 1.0f), c1 = std::clamp(b1, 0.0f, 1.0f),
              c2 = std::clamp(b2, 0.0f, 1.0f);
  hit.depth = t;
  hit.weight =
      (c0 * vertex_weight[0] + c1 * vertex_weight[1] + c2 * vertex_weight[2]) / (c0 + c1 + c2);
  return true;
}

// Whether i's measurement beats j's point: a larger weight, or an equal one from an earlier patch.
bool beats(float weight_i, std::size_t i, float weight_j, std::size_t j) {
  return weight_i > weight_j || (weight_i == weight_j && i < j);
}

// Runs visit(i, hit) for every other patch i that measures pixel (u, v) of patch j.
template <typename Visit>
void forEachHit(std::span<const PatchView> views, std::span<const Relative> to, std::size_t j,
                int u, int v, float cos_max_angle, float max_distance, Visit&& visit) {
  const PatchView& source = views[j];
  const DepthPatch& patch = *source.patch;
  const float z = patch.depth()(u, v);
  const Eigen::Vector3f ray = patch.camera().ray(u, v);
  const Eigen::Vector3f normal = source.normals(u, v);
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (i == j) continue;
    const Eigen::Vector3f d = to[i].rotation * ray;
    Hit hit;
    if (meet(views[i], to[i].translation, d, z, to[i].rotation * normal, cos_max_angle,
             max_distance, hit))
      visit(i, hit);
  }
}

}  // namespace

OverlapReport removeOverlaps(std::span<DepthPatch> patches, const OverlapOptions& options) {
  validate(options);
  const std::size_t count = patches.size();
  std::vector<PatchView> views;
  views.reserve(count);
  for (const DepthPatch& patch : patches) views.push_back(viewOf(patch, options));
  const float cos_max_angle =
      float(std::cos(options.max_normal_angle_deg * std::numbers::pi / 180));

  // relatives[j][i]: patch j's frame in patch i's.
  std::vector<std::vector<Relative>> relatives(count, std::vector<Relative>(count));
  for (std::size_t j = 0; j < count; ++j)
    for (std::size_t i = 0; i < count; ++i)
      if (i != j) relatives[j][i] = relative(patches[j], patches[i]);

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
          forEachHit(views, relatives[j], j, u, v, cos_max_angle, options.max_distance,
                     [&](std::size_t i, const Hit& hit) {
                       yields = yields || beats(hit.weight, i, weight, j);
                     });
          source.yields(u, v) = yields;
        }
    });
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
          forEachHit(views, relatives[j], j, u, v, cos_max_angle, options.max_distance,
                     [&](std::size_t i, const Hit& hit) {
                       met[i].store(true, std::memory_order_relaxed);
                       sum_w += hit.weight;
                       sum_wz += double(hit.weight) * hit.depth;
                       if (beats(hit.weight, i, weight, j))
                         covered = covered || !hit.vertex_yields[0] || !hit.vertex_yields[1] ||
                                   !hit.vertex_yields[2];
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
  }
  for (std::size_t j = 0; j < count; ++j) patches[j].depth() = std::move(result[j]);
  return report;
}

}  // namespace gridscan
