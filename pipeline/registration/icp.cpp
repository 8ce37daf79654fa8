#include "pipeline/registration/icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "pipeline/core/error.h"
#include "pipeline/geometry/projection.h"
#include "pipeline/internal/branchless.h"
#include "pipeline/internal/row_bands.h"

namespace gridscan {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// Pyramid levels beyond this would leave a camera a few pixels wide.
constexpr std::size_t kMaxLevels = 8;

// Rows a thread takes at a time, at every level. The chunks are fixed by the row count alone, so
// their sums, added in chunk order, do not depend on the thread count.
constexpr int kRowsPerChunk = 8;

void validate(const IcpOptions& o) {
  auto fail = [](const std::string& what) { throw Error("icp: " + what); };
  if (o.levels.empty() || o.levels.size() > kMaxLevels)
    fail("levels must hold 1 to " + std::to_string(kMaxLevels) + " levels, not " +
         std::to_string(o.levels.size()));
  for (std::size_t k = 0; k < o.levels.size(); ++k) {
    if (o.levels[k].iterations < 1)
      fail("level " + std::to_string(k) + " must have at least one iteration");
    if (!(o.levels[k].max_distance > 0))
      fail("level " + std::to_string(k) + "'s max_distance must be positive");
  }
  if (!(o.max_normal_angle_deg > 0 && o.max_normal_angle_deg <= 180))
    fail("max_normal_angle_deg must be in (0, 180]");
  if (!(o.kernel_scale > 0)) fail("kernel_scale must be positive");
  if (!(o.rotation_tolerance > 0) || !(o.translation_tolerance > 0))
    fail("the convergence tolerances must be positive");
  if (!(o.noise_tolerance >= 0)) fail("noise_tolerance must not be negative");
  if (!(o.min_overlap >= 0 && o.min_overlap <= 1)) fail("min_overlap must be in [0, 1]");
  if (!(o.min_constraint >= 0)) fail("min_constraint must not be negative");
  if (!(o.max_rms > 0)) fail("max_rms must be positive");
  if (o.threads < 0) fail("threads must not be negative");
  if (o.finest_level < 0 || std::size_t(o.finest_level) >= o.levels.size())
    fail("finest_level must name one of the levels");
}

// The camera of a subsampling by `step` from pixel (0, 0): level pixel u is full pixel step * u,
// so u = fx x + cx becomes u / step = (fx / step) x + cx / step, with the same distortion.
CameraIntrinsics subsampled(const CameraIntrinsics& in, int step) {
  CameraIntrinsics out = in;
  out.width = (in.width + step - 1) / step;
  out.height = (in.height + step - 1) / step;
  out.fx = in.fx / step;
  out.fy = in.fy / step;
  out.cx = in.cx / step;
  out.cy = in.cy / step;
  return out;
}

// What one pass over the correspondences sums, in double: J^T W J and J^T W r about the
// reference point, the weights, r^2 and the count.
struct Sums {
  Matrix6 h = Matrix6::Zero();
  Vector6 g = Vector6::Zero();
  double w = 0;
  double r2 = 0;
  std::size_t n = 0;

  void add(const Sums& o) {
    h += o.h;
    g += o.g;
    w += o.w;
    r2 += o.r2;
    n += o.n;
  }
};

struct LevelPass {
  const DepthPatch& source;
  const NormalMap& source_normals;
  const DepthPatch& target;
  const NormalMap& target_normals;
  float max_distance;
  float cos_max_angle;
  RobustKernel kernel;
  float kernel_scale;
  int threads;
};

// One chunk's correspondences: the rows of J = ((p' - c) x n, n), one after another `capacity`
// apart, the weights and the residuals; zero weight and zero J where a pixel has none, so that
// the sums need no tests.
struct ChunkRows {
  std::size_t capacity;
  std::vector<float> j, w, r;
  explicit ChunkRows(std::size_t n) : capacity(n), j(6 * n), w(n), r(n) {}
  float* row(int k) { return j.data() + std::size_t(k) * capacity; }
};

// The target as the correspondence loop reads it.
struct TargetRows {
  const float *depth, *ray_x, *ray_y, *nx, *ny, *nz;
  int width, height;
};

// The correspondences of one projected source row (x, y, z, cu, cv from projectRow) into `out`
// at `at`: straight-line code (branchless.h), so the row loop vectorises with gathers.
GRIDSCAN_ROW_LOOP
void correspondRow(const float* __restrict x, const float* __restrict y, const float* __restrict z,
                   const std::int32_t* __restrict cu, const std::int32_t* __restrict cv,
                   const float* __restrict snx, const float* __restrict sny,
                   const float* __restrict snz, int n, const TargetRows& t, const float* rot,
                   const float* centre, float max_d2, float cos_max, int kernel, float scale,
                   float* __restrict j0, float* __restrict j1, float* __restrict j2,
                   float* __restrict j3, float* __restrict j4, float* __restrict j5,
                   float* __restrict wo, float* __restrict ro) {
  const float r00 = rot[0], r01 = rot[1], r02 = rot[2], r10 = rot[3], r11 = rot[4], r12 = rot[5];
  const float r20 = rot[6], r21 = rot[7], r22 = rot[8];
  const float c0 = centre[0], c1 = centre[1], c2 = centre[2];
  const bool huber = kernel == int(RobustKernel::kHuber);
  const bool tukey = kernel == int(RobustKernel::kTukey);
  for (int u = 0; u < n; ++u) {
    const bool inside = (std::uint32_t(cu[u]) < std::uint32_t(t.width)) &
                        (std::uint32_t(cv[u]) < std::uint32_t(t.height));
    const std::int32_t j = detail::select(inside, cv[u] * t.width + cu[u], 0);
    const float d = t.depth[j];
    const float ex = x[u] - t.ray_x[j] * d, ey = y[u] - t.ray_y[j] * d, ez = z[u] - d;
    const float nx = t.nx[j], ny = t.ny[j], nz = t.nz[j];
    const float mx = r00 * snx[u] + r01 * sny[u] + r02 * snz[u];
    const float my = r10 * snx[u] + r11 * sny[u] + r12 * snz[u];
    const float mz = r20 * snx[u] + r21 * sny[u] + r22 * snz[u];
    // NaN (no target point, no normal on either side) fails these comparisons.
    const bool ok =
        inside & (ex * ex + ey * ey + ez * ez <= max_d2) & (nx * mx + ny * my + nz * mz >= cos_max);
    const float r = nx * ex + ny * ey + nz * ez;
    const float a = std::fabs(r), s = r / scale;
    const float tukey_w = detail::select(a < scale, (1.0f - s * s) * (1.0f - s * s), 0.0f);
    const float huber_w = detail::select(a <= scale, 1.0f, scale / a);
    const float w = detail::select(huber, huber_w, detail::select(tukey, tukey_w, 1.0f));
    const float px = x[u] - c0, py = y[u] - c1, pz = z[u] - c2;
    j0[u] = detail::select(ok, py * nz - pz * ny, 0.0f);
    j1[u] = detail::select(ok, pz * nx - px * nz, 0.0f);
    j2[u] = detail::select(ok, px * ny - py * nx, 0.0f);
    j3[u] = detail::select(ok, nx, 0.0f);
    j4[u] = detail::select(ok, ny, 0.0f);
    j5[u] = detail::select(ok, nz, 0.0f);
    wo[u] = detail::select(ok, w, 0.0f);
    ro[u] = detail::select(ok, r, 0.0f);
  }
}

// One pass over the source's rows at pose `s2t`: the normal equations of the left perturbation
// about `centre` (target frame), p' -> p' + omega x (p' - centre) + v. Each chunk's rows are
// summed in float by Eigen's matrix product (J W J^T over some 10,000 pixels, the reference point
// near the points keeping the terms small), then in double.
Sums accumulate(const LevelPass& pass, const Pose& s2t, const Eigen::Vector3d& centre) {
  const DepthPatch& s = pass.source;
  const DepthPatch& t = pass.target;
  const int w = s.width(), h = s.height();
  const Eigen::Matrix3f rot = s2t.rotation.cast<float>();
  const Eigen::Vector3f tr = s2t.translation.cast<float>();
  const Eigen::Matrix<float, 3, 3, Eigen::RowMajor> rot_rows = rot;
  const Eigen::Vector3f c = centre.cast<float>();
  const ProjectionLens lens(t.camera());
  const TargetRows target{t.depth().data(),
                          t.camera().rayX().data(),
                          t.camera().rayY().data(),
                          pass.target_normals.x.data(),
                          pass.target_normals.y.data(),
                          pass.target_normals.z.data(),
                          t.width(),
                          t.height()};
  const float max_d2 = pass.max_distance * pass.max_distance;
  const float scale = pass.kernel_scale * pass.max_distance;
  std::vector<Sums> chunks(std::size_t((h + kRowsPerChunk - 1) / kRowsPerChunk));
  detail::forRowChunks(h, pass.threads, kRowsPerChunk, [&](const auto& take) {
    const std::size_t row = static_cast<std::size_t>(w);
    std::vector<float> x(row), y(row), z(row);
    std::vector<std::int32_t> cu(row), cv(row);
    ChunkRows rows(row * kRowsPerChunk);
    Eigen::Matrix<float, 6, Eigen::Dynamic> weighted;
    for (int v_begin, v_end; take(v_begin, v_end);) {
      for (int v = v_begin; v < v_end; ++v) {
        projectRow(s.depth().row(v), s.camera().rayX().row(v), s.camera().rayY().row(v), w, rot, tr,
                   lens, t.width(), t.height(), x.data(), y.data(), z.data(), cu.data(), cv.data());
        const std::size_t at = std::size_t(v - v_begin) * row;
        correspondRow(x.data(), y.data(), z.data(), cu.data(), cv.data(),
                      pass.source_normals.x.row(v), pass.source_normals.y.row(v),
                      pass.source_normals.z.row(v), w, target, rot_rows.data(), c.data(), max_d2,
                      pass.cos_max_angle, int(pass.kernel), scale, rows.row(0) + at,
                      rows.row(1) + at, rows.row(2) + at, rows.row(3) + at, rows.row(4) + at,
                      rows.row(5) + at, rows.w.data() + at, rows.r.data() + at);
      }
      const Eigen::Index n = Eigen::Index(v_end - v_begin) * Eigen::Index(w);
      const Eigen::Map<const Eigen::Matrix<float, 6, Eigen::Dynamic, Eigen::RowMajor>, 0,
                       Eigen::OuterStride<>>
          jac(rows.j.data(), 6, n, Eigen::OuterStride<>(Eigen::Index(rows.capacity)));
      const Eigen::Map<const Eigen::VectorXf> weight(rows.w.data(), n), residual(rows.r.data(), n);
      weighted.resize(6, n);
      weighted.noalias() = jac * weight.asDiagonal();
      Sums& acc = chunks[std::size_t(v_begin / kRowsPerChunk)];
      acc.h = (weighted * jac.transpose()).cast<double>();
      acc.g = (weighted * residual).cast<double>();
      acc.w = double(weight.sum());
      acc.r2 = double(residual.squaredNorm());
      acc.n = std::size_t((weight.array() > 0).count());
    }
  });
  Sums total;
  for (const Sums& chunk : chunks) total.add(chunk);
  return total;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& c) {
  Eigen::Matrix3d m;
  m << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  return m;
}

std::string formatted(const char* fmt, double a, double b) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

}  // namespace

const char* icpFailureName(IcpFailure failure) {
  switch (failure) {
    case IcpFailure::kNone:
      return "none";
    case IcpFailure::kTooFewCorrespondences:
      return "too few correspondences";
    case IcpFailure::kInsufficientOverlap:
      return "insufficient overlap";
    case IcpFailure::kDegenerate:
      return "degenerate";
    case IcpFailure::kNotConverged:
      return "not converged";
    case IcpFailure::kResidualTooLarge:
      return "residual too large";
  }
  return "unknown";
}

IcpPyramid icpPyramid(const DepthPatch& patch, const IcpOptions& options) {
  validate(options);
  const Grid<float>* confidence = options.min_confidence > 0 ? patch.confidence() : nullptr;
  IcpPyramid pyramid;
  for (std::size_t k = 0; k < options.levels.size(); ++k) {
    const int step = 1 << k;
    std::shared_ptr<const CameraModel> camera =
        k == 0 ? patch.cameraPtr()
               : CameraModel::shared(subsampled(patch.camera().intrinsics(), step));
    Grid<float> depth(camera->width(), camera->height());
    for (int v = 0; v < depth.height(); ++v)
      for (int u = 0; u < depth.width(); ++u) {
        const float d = patch.depth()(step * u, step * v);
        const bool keep =
            !confidence || (*confidence)(step * u, step * v) >= options.min_confidence;
        depth(u, v) = keep ? d : std::numeric_limits<float>::quiet_NaN();
      }
    DepthPatch level(std::move(camera), std::move(depth));
    level.setPose(patch.pose());
    // The valid points' count, centroid and RMS radius about it, in the camera frame.
    std::size_t n = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double squares = 0;
    for (int v = 0; v < level.height(); ++v)
      for (int u = 0; u < level.width(); ++u)
        if (level.valid(u, v)) {
          const Eigen::Vector3d p = level.point(u, v).cast<double>();
          ++n, sum += p, squares += p.squaredNorm();
        }
    const Eigen::Vector3d centroid = n ? Eigen::Vector3d(sum / double(n)) : sum;
    pyramid.valid.push_back(n);
    pyramid.centroid.push_back(centroid);
    pyramid.radius.push_back(
        n ? std::sqrt(std::max(squares / double(n) - centroid.squaredNorm(), 0.0)) : 0.0);
    pyramid.normals.push_back(pointNormals(level, options.connectivity, options.threads));
    pyramid.levels.push_back(std::move(level));
  }
  return pyramid;
}

IcpResult alignPair(const IcpPyramid& source, const IcpPyramid& target,
                    const Pose& initial_source_to_target, const IcpOptions& options) {
  validate(options);
  const std::size_t levels = options.levels.size();
  if (source.levels.size() != levels || target.levels.size() != levels)
    throw Error("icp: the pyramids have " + std::to_string(source.levels.size()) + " and " +
                std::to_string(target.levels.size()) + " levels, the options " +
                std::to_string(levels));
  const float cos_max_angle =
      float(std::cos(double(options.max_normal_angle_deg) * std::numbers::pi / 180));
  IcpResult result;
  auto fail = [&](IcpFailure failure, const std::string& why) {
    result.failure = failure;
    result.message = std::string(icpFailureName(failure)) + " at pyramid level " +
                     std::to_string(result.level) + ": " + why;
    return result;
  };
  Pose s2t = initial_source_to_target;
  const std::size_t finest = std::size_t(options.finest_level);
  for (std::size_t k = levels; k-- > finest;) {
    const IcpLevel& level = options.levels[k];
    const LevelPass pass{source.levels[k],  source.normals[k],    target.levels[k],
                         target.normals[k], level.max_distance,   cos_max_angle,
                         options.kernel,    options.kernel_scale, options.threads};
    // Rotation in radians times the radius is mm at the typical point: the scaled, unit-weight
    // system's eigenvalues are how much of a unit motion the average residual sees.
    Vector6 scale = Vector6::Ones();
    scale.head<3>().setConstant(std::max(source.radius[k], 1e-3));
    Vector6 last_step = Vector6::Zero();
    bool converged = false;
    for (int iteration = 0; iteration < level.iterations && !converged; ++iteration) {
      // The step is solved about the source's centroid c where it now is: near the points, so
      // that rotation and translation are nearly independent and the float sums stay small.
      const Eigen::Vector3d c = s2t * source.centroid[k];
      const Sums s = accumulate(pass, s2t, c);
      ++result.iterations;
      result.level = int(k);
      result.correspondences = s.n;
      result.overlap = source.valid[k] ? double(s.n) / double(source.valid[k]) : 0;
      if (s.n < options.min_correspondences || !(s.w > 0))
        return fail(IcpFailure::kTooFewCorrespondences,
                    std::to_string(s.n) + " correspondences, fewer than " +
                        std::to_string(options.min_correspondences));
      if (result.overlap < options.min_overlap)
        return fail(IcpFailure::kInsufficientOverlap,
                    formatted("%.4f of the source's points have a correspondence, less than %.4f",
                              result.overlap, options.min_overlap));
      result.rms = std::sqrt(s.r2 / double(s.n));
      // J about c is M J about the origin, M = [I, -[c]x; 0, I].
      Matrix6 m_inverse = Matrix6::Identity();
      m_inverse.topRightCorner<3, 3>() = skew(c);
      result.information = m_inverse * s.h * m_inverse.transpose();
      const Matrix6 normalised =
          scale.cwiseInverse().asDiagonal() * s.h * scale.cwiseInverse().asDiagonal() / s.w;
      result.constraint = Eigen::SelfAdjointEigenSolver<Matrix6>(normalised, Eigen::EigenvaluesOnly)
                              .eigenvalues()(0);
      // Levenberg-style damping of the motions the residuals see less than min_constraint does:
      // a poor start's correspondences (or a plane) may leave one nearly free, and an undamped
      // step would throw the pose along it. The damping vanishes with the gradient, so it moves
      // no converged pose; a system still that weak at the end is a failure.
      const Matrix6 damping =
          (options.min_constraint * s.w) * scale.cwiseProduct(scale).asDiagonal().toDenseMatrix();
      Vector6 step = -(s.h + damping).ldlt().solve(s.g);
      // A coarse level whose step undoes the last one has reached where its correspondences
      // flip between two sets: it takes half the step, to the middle, and leaves the rest to the
      // finer levels.
      const bool reversed =
          k > finest && scale.cwiseProduct(step).dot(scale.cwiseProduct(last_step)) <
                            -0.5 * scale.cwiseProduct(step).squaredNorm();
      if (reversed) step *= 0.5;
      last_step = step;
      const Eigen::Vector3d omega = step.head<3>(), shift = step.tail<3>();
      const Pose turn = Pose::fromAxisAngle(omega, Eigen::Vector3d::Zero());
      // Turn about c, then shift: p -> R (p - c) + c + shift.
      s2t = Pose{turn.rotation, c + shift - turn.rotation * c} * s2t;
      const bool below_noise =
          std::sqrt(std::max(0.0, step.dot(s.h * step))) < options.noise_tolerance * result.rms;
      converged = reversed || below_noise ||
                  (omega.norm() < options.rotation_tolerance &&
                   shift.norm() < options.translation_tolerance);
    }
    if (k == finest && !converged)
      return fail(IcpFailure::kNotConverged,
                  formatted("%.0f iterations without a step below the tolerances (last rms %.4g "
                            "mm)",
                            double(level.iterations), result.rms));
  }
  if (!(result.constraint >= options.min_constraint))
    return fail(IcpFailure::kDegenerate,
                formatted("the least constrained motion has eigenvalue %.3g, below %.3g: the "
                          "surfaces let the pose slide",
                          result.constraint, options.min_constraint));
  if (result.rms > options.max_rms)
    return fail(IcpFailure::kResidualTooLarge,
                formatted("RMS residual %.4g mm, above %.4g mm", result.rms, options.max_rms));
  result.source_to_target = s2t;
  return result;
}

IcpResult alignPair(const DepthPatch& source, const DepthPatch& target, const IcpOptions& options) {
  return alignPair(icpPyramid(source, options), icpPyramid(target, options),
                   target.pose().inverse() * source.pose(), options);
}

}  // namespace gridscan
