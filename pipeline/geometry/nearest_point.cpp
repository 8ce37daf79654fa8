#include "pipeline/geometry/nearest_point.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/geometry/projection.h"
#include "pipeline/internal/branchless.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

void validate(const NearestPointOptions& options) {
  if (options.window < 1 || options.window % 2 == 0)
    throw Error("nearest point: window must be odd and at least 1, not " +
                std::to_string(options.window));
  if (!(options.max_distance > 0)) throw Error("nearest point: max_distance must be positive");
  if (options.threads < 0) throw Error("nearest point: threads must not be negative");
}

void requireNormalsOf(const NormalMap* normals, int w, int h) {
  if (normals && (normals->width() != w || normals->height() != h))
    throw Error("nearest point: the target normals are " + std::to_string(normals->width()) + "x" +
                std::to_string(normals->height()) + ", the target " + std::to_string(w) + "x" +
                std::to_string(h));
}

void resize(NearestPoints& out, int w, int h, bool with_normals) {
  if (out.index.width() != w || out.index.height() != h) {
    out.index = Grid<std::int32_t>(w, h);
    out.distance = Grid<float>(w, h);
  }
  if (!with_normals) {
    out.normal = NormalMap{};
  } else if (out.normal.width() != w || out.normal.height() != h) {
    out.normal = NormalMap{Grid<float>(w, h), Grid<float>(w, h), Grid<float>(w, h)};
  }
}

void writeNormal(NearestPoints& out, std::size_t i, const NormalMap* normals, std::int32_t match) {
  if (!normals) return;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const bool found = match >= 0;
  out.normal.x[i] = found ? normals->x[std::size_t(match)] : nan;
  out.normal.y[i] = found ? normals->y[std::size_t(match)] : nan;
  out.normal.z[i] = found ? normals->z[std::size_t(match)] : nan;
}

// ---- The reference path, through the GridSurface interface, in the surface's scalar type. ----

template <GridSurface S>
struct Match {
  std::int32_t index = -1;
  typename S::Scalar squared_distance = 0;
};

// The window search around the projection of camera-frame point q.
template <GridSurface S>
Match<S> searchAround(const S& target, const Eigen::Vector3d& q, double r2_limit,
                      const NearestPointOptions& options) {
  using T = typename S::Scalar;
  Match<S> best;
  if (!(q.z() > 0)) return best;
  const Eigen::Vector2d n(q.x() / q.z(), q.y() / q.z());
  if (!(n.squaredNorm() <= r2_limit)) return best;
  const CameraIntrinsics& in = target.camera().intrinsics();
  const Eigen::Vector2d d = in.distort(n);
  const int w = target.width(), h = target.height(), r = options.window / 2;
  const double pu = in.fx * d.x() + in.cx, pv = in.fy * d.y() + in.cy;
  if (!(pu > -r - 1 && pu < w + r && pv > -r - 1 && pv < h + r)) return best;
  const int cu = int(std::floor(pu + 0.5)), cv = int(std::floor(pv + 0.5));
  const Eigen::Matrix<T, 3, 1> p = q.cast<T>();
  best.squared_distance = T(options.max_distance) * T(options.max_distance);
  for (int v = std::max(cv - r, 0); v <= std::min(cv + r, h - 1); ++v)
    for (int u = std::max(cu - r, 0); u <= std::min(cu + r, w - 1); ++u) {
      if (!target.valid(u, v)) continue;
      const T s = (Eigen::Matrix<T, 3, 1>(target.point(u, v)) - p).squaredNorm();
      if (s < best.squared_distance) best = {v * w + u, s};
    }
  return best;
}

// ---- The fast path on DepthPatch: float, row buffers, loops that vectorise. ----

// Rows a thread takes at a time: about 10,000 queries, a fraction of a millisecond.
constexpr int kRowsPerChunk = 8;

// One source row moved into the target frame and projected: point (x, y, z), centre pixel, and
// the window's top-left pixel index when the vector search can take it (-1 when not).
struct ProjectedRow {
  std::vector<float> x, y, z;
  std::vector<std::int32_t> cu, cv, corner;
  explicit ProjectedRow(int w)
      : x(std::size_t(w)),
        y(std::size_t(w)),
        z(std::size_t(w)),
        cu(std::size_t(w)),
        cv(std::size_t(w)),
        corner(std::size_t(w)) {}
};

// The widest window the vector search takes (searchRow), and the pixels it reads of each row.
constexpr int kMaxVectorRadius = 3;
constexpr int kVectorLanes = 8;

// Where the vector search (searchRow) can take each projected query: the top-left pixel index of
// its window of radius r when the window is inside the target with the 8 columns the search reads
// (-1 when not). A query that projects nowhere (kProjectsNowhere) fails the first test.
GRIDSCAN_ROW_LOOP
void vectorCorners(const std::int32_t* cu, const std::int32_t* cv, int n, int tw, int th, int r,
                   std::int32_t* __restrict corner) {
  for (int u = 0; u < n; ++u) {
    const bool vector = (r <= kMaxVectorRadius) & (cu[u] - r >= 0) &
                        (cu[u] - r + kVectorLanes <= tw) & (cv[u] - r >= 0) & (cv[u] + r < th);
    corner[u] = detail::select(vector, (cv[u] - r) * tw + (cu[u] - r), -1);
  }
}

// The target patch as the search reads it.
struct TargetView {
  const float *depth, *ray_x, *ray_y;
  int width, height;
};

// The scalar window search, for any window and where it crosses the target's border: the first
// pixel in row-major order among equal distances.
inline std::int32_t searchWindow(const TargetView& t, int cu, int cv, int r, float x, float y,
                                 float z, float& best) {
  std::int32_t match = -1;
  const int u_lo = std::max(cu - r, 0), u_hi = std::min(cu + r, t.width - 1);
  for (int tv = std::max(cv - r, 0); tv <= std::min(cv + r, t.height - 1); ++tv) {
    const std::ptrdiff_t base = std::ptrdiff_t(tv) * t.width;
    for (int tu = u_lo; tu <= u_hi; ++tu) {
      const float d = t.depth[base + tu];
      const float ex = x - t.ray_x[base + tu] * d, ey = y - t.ray_y[base + tu] * d, ez = z - d;
      const float s = ex * ex + ey * ey + ez * ez;
      if (s < best) best = s, match = std::int32_t(base + tu);
    }
  }
  return match;
}

// The window search for one projected source row, window 2 * kR + 1 (at most 7): for each query
// the nearest target pixel (-1 when none) and its distance. A window inside the target is searched
// 8 pixels of a row at once (GCC vector extensions: two SSE registers, or one AVX register in the
// AVX2 clone), the lanes past the window ignored; windows crossing the target's border take the
// scalar search. The minimum runs down the rows lane by lane, then across the lanes; the winner is
// the smallest window position holding it, found by an integer minimum in the same way, so no
// chain of selects runs through the window. It returns what the scalar search does, ties included.
template <int kR>
GRIDSCAN_ROW_LOOP void searchRow(const ProjectedRow& row, int n, const TargetView& t, float max_d2,
                                 std::int32_t* __restrict match_out,
                                 float* __restrict distance_out) {
  using Floats8 = float __attribute__((vector_size(32)));
  using Ints8 = std::int32_t __attribute__((vector_size(32)));
  static_assert(kR <= kMaxVectorRadius && kVectorLanes == 8);
  constexpr int kRows = 2 * kR + 1;
  constexpr int kBias = 64;  // above any window position (at most 7 * 7)
  const Ints8 lane = {0, 1, 2, 3, 4, 5, 6, 7};
  const Ints8 in_window = lane < kRows;
  const Floats8 inf = Floats8{} + std::numeric_limits<float>::infinity();
  // Window position k * kRows + lane of each row's lanes, minus kBias so that a masked-off lane
  // (0) loses every signed minimum to a hit (negative).
  Ints8 position[kRows];
  for (int k = 0; k < kRows; ++k) position[k] = (lane + (k * kRows - kBias)) & in_window;
  // A window position's pixel, relative to the window's top-left.
  std::int32_t offset[kBias + 1] = {};
  for (int k = 0; k < kRows; ++k)
    for (int j = 0; j < kRows; ++j) offset[k * kRows + j] = k * t.width + j;
  // Minimum over the 8 lanes, into every lane: three swap-and-combine steps.
  const Ints8 swaps[3] = {
      {4, 5, 6, 7, 0, 1, 2, 3}, {2, 3, 0, 1, 6, 7, 4, 5}, {1, 0, 3, 2, 5, 4, 7, 6}};

  // Query i, whose window is inside and starts at `corner`: the match (-1 when none) and its
  // squared distance in `best`.
  auto vectorSearch = [&](std::size_t i, std::int32_t corner, float& best) {
    const float x = row.x[i], y = row.y[i], z = row.z[i];
    // The running minimum is `s < m ? s : m`, one MINPS: a NaN distance (an invalid pixel)
    // compares false and leaves m as it was, so invalid pixels need no mask.
    Floats8 s[kRows], m = inf;
    for (int k = 0; k < kRows; ++k) {
      const std::ptrdiff_t at = corner + std::ptrdiff_t(k) * t.width;
      Floats8 d, rx, ry;
      std::memcpy(&d, t.depth + at, sizeof d);
      std::memcpy(&rx, t.ray_x + at, sizeof rx);
      std::memcpy(&ry, t.ray_y + at, sizeof ry);
      const Floats8 ex = x - rx * d, ey = y - ry * d, ez = z - d;
      s[k] = ex * ex + ey * ey + ez * ez;
      m = s[k] < m ? s[k] : m;
    }
    m = in_window ? m : inf;  // the lanes past the window hold pixels outside it
    for (const Ints8& swap : swaps) {
      const Floats8 other = __builtin_shuffle(m, swap);
      m = other < m ? other : m;
    }
    // The first position in row-major order that holds the minimum (when nothing is valid the
    // minimum is infinite: no match, whatever the position).
    Ints8 first = {};
    for (int k = 0; k < kRows; ++k) {
      const Ints8 at = position[k] & (s[k] == m);
      first = at < first ? at : first;
    }
    for (const Ints8& swap : swaps) {
      const Ints8 other = __builtin_shuffle(first, swap);
      first = other < first ? other : first;
    }
    const bool found = m[0] < max_d2;
    best = found ? m[0] : max_d2;
    return found ? corner + offset[first[0] + kBias] : std::int32_t(-1);
  };
  for (int u = 0; u < n; ++u) {
    const std::size_t i = std::size_t(u);
    float best = max_d2;
    const std::int32_t corner = row.corner[i];
    const std::int32_t match =
        corner >= 0 ? vectorSearch(i, corner, best)
                    : searchWindow(t, row.cu[i], row.cv[i], kR, row.x[i], row.y[i], row.z[i], best);
    match_out[u] = match;
    distance_out[u] = match >= 0 ? std::sqrt(best) : std::numeric_limits<float>::quiet_NaN();
  }
}

// Any window: the scalar search.
void searchRowScalar(const ProjectedRow& row, int n, const TargetView& t, int r, float max_d2,
                     std::int32_t* match_out, float* distance_out) {
  for (int u = 0; u < n; ++u) {
    const std::size_t i = std::size_t(u);
    float best = max_d2;
    const std::int32_t match =
        searchWindow(t, row.cu[i], row.cv[i], r, row.x[i], row.y[i], row.z[i], best);
    match_out[u] = match;
    distance_out[u] = match >= 0 ? std::sqrt(best) : std::numeric_limits<float>::quiet_NaN();
  }
}

}  // namespace

void nearestPoints(const DepthPatch& source, const DepthPatch& target, NearestPoints& out,
                   const NearestPointOptions& options, const NormalMap* target_normals) {
  validate(options);
  requireNormalsOf(target_normals, target.width(), target.height());
  const int w = source.width(), h = source.height();
  const int tw = target.width(), th = target.height();
  resize(out, w, h, target_normals != nullptr);
  const Pose s2t = target.pose().inverse() * source.pose();
  const Eigen::Matrix3f rot = s2t.rotation.cast<float>();
  const Eigen::Vector3f tr = s2t.translation.cast<float>();
  const ProjectionLens lens(target.camera());
  const TargetView view{target.depth().data(), target.camera().rayX().data(),
                        target.camera().rayY().data(), tw, th};
  const int r = options.window / 2;
  const float max_d2 = options.max_distance * options.max_distance;

  // Rows in chunks taken in turn: the queries' cost varies across the rows (with how many are
  // valid and how many windows cross the border), and fixed bands would leave a thread idle.
  detail::forRowChunks(h, options.threads, kRowsPerChunk, [&](const auto& take) {
    ProjectedRow row(w);
    for (int v_begin, v_end; take(v_begin, v_end);)
      for (int v = v_begin; v < v_end; ++v) {
        projectRow(source.depth().row(v), source.camera().rayX().row(v),
                   source.camera().rayY().row(v), w, rot, tr, lens, tw, th, row.x.data(),
                   row.y.data(), row.z.data(), row.cu.data(), row.cv.data());
        vectorCorners(row.cu.data(), row.cv.data(), w, tw, th, r, row.corner.data());
        std::int32_t* index = out.index.row(v);
        float* distance = out.distance.row(v);
        switch (r) {
          case 0:
            searchRow<0>(row, w, view, max_d2, index, distance);
            break;
          case 1:
            searchRow<1>(row, w, view, max_d2, index, distance);
            break;
          case 2:
            searchRow<2>(row, w, view, max_d2, index, distance);
            break;
          case 3:
            searchRow<3>(row, w, view, max_d2, index, distance);
            break;
          default:
            searchRowScalar(row, w, view, r, max_d2, index, distance);
        }
        if (target_normals)
          for (int u = 0; u < w; ++u)
            writeNormal(out, std::size_t(v) * std::size_t(w) + std::size_t(u), target_normals,
                        index[u]);
      }
  });
}

NearestPoints nearestPoints(const DepthPatch& source, const DepthPatch& target,
                            const NearestPointOptions& options, const NormalMap* target_normals) {
  NearestPoints out;
  nearestPoints(source, target, out, options, target_normals);
  return out;
}

template <GridSurface S>
NearestPoint nearestPointInCamera(const S& target, const Eigen::Vector3d& camera_point,
                                  const NearestPointOptions& options,
                                  const NormalMap* target_normals) {
  validate(options);
  requireNormalsOf(target_normals, target.width(), target.height());
  const Match<S> m =
      searchAround(target, camera_point, projectionRadiusSquaredLimit(target.camera()), options);
  NearestPoint result;
  if (m.index < 0) return result;
  result.u = m.index % target.width();
  result.v = m.index / target.width();
  result.distance = float(std::sqrt(m.squared_distance));
  if (target_normals) result.normal = (*target_normals)(result.u, result.v);
  return result;
}

NearestPoint nearestPoint(const DepthPatch& target, const Eigen::Vector3d& world_point,
                          const NearestPointOptions& options, const NormalMap* target_normals) {
  return nearestPointInCamera(target, target.pose().inverse() * world_point, options,
                              target_normals);
}

template <GridSurface S>
NearestPoints nearestPoints(const S& source, const Pose& source_to_target, const S& target,
                            const NearestPointOptions& options, const NormalMap* target_normals) {
  validate(options);
  requireNormalsOf(target_normals, target.width(), target.height());
  const int w = source.width(), h = source.height();
  NearestPoints out;
  resize(out, w, h, target_normals != nullptr);
  const double r2_limit = projectionRadiusSquaredLimit(target.camera());
  detail::forRowBands(h, options.threads, [&](int v_begin, int v_end) {
    for (int v = v_begin; v < v_end; ++v)
      for (int u = 0; u < w; ++u) {
        Match<S> m;
        if (source.valid(u, v))
          m = searchAround(target, source_to_target * source.point(u, v).template cast<double>(),
                           r2_limit, options);
        const std::size_t i = std::size_t(v) * std::size_t(w) + std::size_t(u);
        out.index[i] = m.index;
        out.distance[i] = m.index >= 0 ? float(std::sqrt(m.squared_distance))
                                       : std::numeric_limits<float>::quiet_NaN();
        writeNormal(out, i, target_normals, m.index);
      }
  });
  return out;
}

template NearestPoint nearestPointInCamera(const PointArray&, const Eigen::Vector3d&,
                                           const NearestPointOptions&, const NormalMap*);
template NearestPoint nearestPointInCamera(const PointerArray&, const Eigen::Vector3d&,
                                           const NearestPointOptions&, const NormalMap*);
template NearestPoint nearestPointInCamera(const DepthArray&, const Eigen::Vector3d&,
                                           const NearestPointOptions&, const NormalMap*);
template NearestPoint nearestPointInCamera(const DepthPatch&, const Eigen::Vector3d&,
                                           const NearestPointOptions&, const NormalMap*);
template NearestPoints nearestPoints(const PointArray&, const Pose&, const PointArray&,
                                     const NearestPointOptions&, const NormalMap*);
template NearestPoints nearestPoints(const PointerArray&, const Pose&, const PointerArray&,
                                     const NearestPointOptions&, const NormalMap*);
template NearestPoints nearestPoints(const DepthArray&, const Pose&, const DepthArray&,
                                     const NearestPointOptions&, const NormalMap*);
template NearestPoints nearestPoints(const DepthPatch&, const Pose&, const DepthPatch&,
                                     const NearestPointOptions&, const NormalMap*);

}  // namespace gridscan
