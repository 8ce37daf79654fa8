#include "calib/rig_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "calib/lens.h"
#include "calib/opencv_calibration.h"
#include "pipeline/core/camera_model.h"
#include "pipeline/core/error.h"

namespace gridscan::calib {
namespace {

using PoseBlock = std::array<double, 6>;  // axis-angle, translation
using Vector24 = Eigen::Matrix<double, 24, 1>;

PoseBlock toBlock(const Pose& pose) {
  const Eigen::AngleAxisd aa(pose.rotation);
  const Eigen::Vector3d r = aa.angle() * aa.axis();
  return {r.x(), r.y(), r.z(), pose.translation.x(), pose.translation.y(), pose.translation.z()};
}

Pose fromBlock(const PoseBlock& b) {
  return Pose::fromAxisAngle({b[0], b[1], b[2]}, {b[3], b[4], b[5]});
}

template <typename T>
void transform(const T* pose, const T* point, T* out) {
  ceres::AngleAxisRotatePoint(pose, point, out);
  out[0] += pose[3], out[1] += pose[4], out[2] += pose[5];
}

struct CameraCornerCost {
  Eigen::Vector3d object;
  Eigen::Vector2d observed;
  double weight;
  template <typename T>
  bool operator()(const T* camera, const T* board, T* residual) const {
    const T point[3] = {T(object.x()), T(object.y()), T(object.z())};
    T in_camera[3], pixel[2];
    transform(board, point, in_camera);
    projectPoint(camera, in_camera, pixel);
    residual[0] = (pixel[0] - observed.x()) * weight;
    residual[1] = (pixel[1] - observed.y()) * weight;
    return true;
  }
};

// The board point seen at the observed camera pixel, projected into the projector (see the
// header: the projector corner was read at that pixel).
struct ProjectorCornerCost {
  Eigen::Vector2d camera_pixel;
  Eigen::Vector2d observed;
  double weight;
  template <typename T>
  bool operator()(const T* camera, const T* board, const T* projector, const T* extrinsics,
                  T* residual) const {
    T x, y;
    normalizedFromPixel(camera, camera_pixel.x(), camera_pixel.y(), x, y);
    const T unit_z[3] = {T(0), T(0), T(1)};
    T normal[3];
    ceres::AngleAxisRotatePoint(board, unit_z, normal);
    const T s = (normal[0] * board[3] + normal[1] * board[4] + normal[2] * board[5]) /
                (normal[0] * x + normal[1] * y + normal[2]);
    const T on_board[3] = {s * x, s * y, s};
    T in_projector[3], pixel[2];
    transform(extrinsics, on_board, in_projector);
    projectPoint(projector, in_projector, pixel);
    residual[0] = (pixel[0] - observed.x()) * weight;
    residual[1] = (pixel[1] - observed.y()) * weight;
    return true;
  }
};

class Progress : public ceres::IterationCallback {
 public:
  explicit Progress(std::function<void(const std::string&)> out, std::string stage)
      : out_(std::move(out)), stage_(std::move(stage)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    char line[200];
    std::snprintf(line, sizeof line,
                  "%s: iteration %3d  cost %.6e  change %.3e  |gradient| %.3e  |step| %.3e",
                  stage_.c_str(), s.iteration, s.cost, s.cost_change, s.gradient_max_norm,
                  s.step_norm);
    out_(line);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  std::function<void(const std::string&)> out_;
  std::string stage_;
};

// The average rotation and translation of camera_to_projector over the views' two poses.
Pose averageExtrinsics(const std::vector<Pose>& board_to_camera,
                       const std::vector<Pose>& board_to_projector) {
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  Eigen::Quaterniond first;
  for (std::size_t i = 0; i < board_to_camera.size(); ++i) {
    const Pose c2p = board_to_projector[i] * board_to_camera[i].inverse();
    Eigen::Quaterniond q(c2p.rotation);
    if (i == 0) first = q;
    if (q.dot(first) < 0) q.coeffs() *= -1;
    q_sum += q.coeffs();
    t_sum += c2p.translation;
  }
  Pose out;
  out.rotation = Eigen::Quaterniond(q_sum.normalized()).toRotationMatrix();
  out.translation = t_sum / double(board_to_camera.size());
  return out;
}

}  // namespace

std::string uncoveredRegions(const std::vector<BoardObservation>& views, int width, int height) {
  bool covered[3][3] = {};
  for (const BoardObservation& v : views)
    for (const Eigen::Vector2d& c : v.camera) {
      const int i = std::clamp(int(3 * c.x() / width), 0, 2),
                j = std::clamp(int(3 * c.y() / height), 0, 2);
      covered[j][i] = true;
    }
  static const char* rows[3] = {"top", "middle", "bottom"};
  static const char* cols[3] = {"left", "centre", "right"};
  std::string out;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i)
      if (!covered[j][i]) out += (out.empty() ? "" : ", ") + std::string(rows[j]) + " " + cols[i];
  return out.empty() ? "every ninth of the image has corners" : "no corners yet in the " + out;
}

namespace {

struct Problem {
  IntrinsicBlock camera, projector;
  PoseBlock extrinsics;
  std::vector<PoseBlock> boards;
};

// Triangulated depth of camera pixel `pixel` whose projector pixel is `projector_pixel`, under the
// parameters `theta` (the 24 of the covariance): the closest approach of the two rays.
double triangulate(const Vector24& theta, const Eigen::Vector2d& pixel,
                   const Eigen::Vector2d& projector_pixel) {
  double x, y, xp, yp;
  normalizedFromPixel(theta.data(), pixel.x(), pixel.y(), x, y);
  normalizedFromPixel(theta.data() + 9, projector_pixel.x(), projector_pixel.y(), xp, yp);
  const Pose c2p = Pose::fromAxisAngle(theta.segment<3>(18), theta.segment<3>(21));
  const Eigen::Vector3d origin = -c2p.rotation.transpose() * c2p.translation;
  const Eigen::Vector3d a(x, y, 1), b = c2p.rotation.transpose() * Eigen::Vector3d(xp, yp, 1);
  // min |s a - origin - q b|^2 over s, q.
  Eigen::Matrix2d m;
  m << a.dot(a), -a.dot(b), -a.dot(b), b.dot(b);
  const Eigen::Vector2d rhs(a.dot(origin), -b.dot(origin));
  return (m.inverse() * rhs).x();
}

Eigen::Vector2d projectInto(const Vector24& theta, const Eigen::Vector3d& point_camera) {
  const Pose c2p = Pose::fromAxisAngle(theta.segment<3>(18), theta.segment<3>(21));
  const Eigen::Vector3d p = c2p * point_camera;
  Eigen::Vector2d pixel;
  projectPoint(theta.data() + 9, p.data(), pixel.data());
  return pixel;
}

// Gradient by central differences, each parameter stepped by a size suited to its scale.
template <int Rows, typename F>
Eigen::Matrix<double, Rows, 24> jacobian(const Vector24& theta, F f) {
  Eigen::Matrix<double, Rows, 24> j;
  for (int i = 0; i < 24; ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(theta[i]));
    Vector24 plus = theta, minus = theta;
    plus[i] += h, minus[i] -= h;
    j.col(i) = (f(plus) - f(minus)) / (2 * h);
  }
  return j;
}

}  // namespace

CalibrationResult calibrateRig(const std::vector<BoardObservation>& all_views, int camera_width,
                               int camera_height, int projector_width, int projector_height,
                               const CalibrationOptions& options) {
  const auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };
  CalibrationResult result;
  std::vector<BoardObservation> views;
  for (const BoardObservation& v : all_views) {
    if (!v.found)
      result.skipped.push_back(v.name + ": " + v.problem);
    else if (int(v.corner.size()) < kMinimumCorners)
      result.skipped.push_back(v.name + ": " + std::to_string(v.corner.size()) +
                               " corners with a projector pixel, fewer than " +
                               std::to_string(kMinimumCorners));
    else
      views.push_back(v);
  }
  if (int(views.size()) < kMinimumViews)
    throw Error("calibration: " + std::to_string(views.size()) + " good board views of " +
                std::to_string(all_views.size()) + "; needs at least " +
                std::to_string(kMinimumViews) + ", so " +
                std::to_string(kMinimumViews - int(views.size())) +
                " more, tilted differently and placed where corners are missing (" +
                uncoveredRegions(views, camera_width, camera_height) + ")");

  // The start: OpenCV per device, the extrinsics from the views' two board poses.
  const DeviceCalibration camera_init =
      opencvCalibrateDevice(views, Device::kCamera, camera_width, camera_height);
  const DeviceCalibration projector_init =
      opencvCalibrateDevice(views, Device::kProjector, projector_width, projector_height);
  say("initial: OpenCV calibrateCamera RMS camera " + std::to_string(camera_init.rms_px) +
      " px, projector " + std::to_string(projector_init.rms_px) + " px");
  Problem p;
  p.camera = toBlock(camera_init.intrinsics);
  p.projector = toBlock(projector_init.intrinsics);
  p.extrinsics =
      toBlock(averageExtrinsics(camera_init.board_to_device, projector_init.board_to_device));
  for (const Pose& pose : camera_init.board_to_device) p.boards.push_back(toBlock(pose));
  result.initial.camera = CameraModel::shared(camera_init.intrinsics);
  result.initial.projector.intrinsics = projector_init.intrinsics;
  result.initial.camera_to_projector = fromBlock(p.extrinsics);

  // Solve, re-estimate each device's noise from the residuals, and solve again with those
  // weights; a second round settles them.
  double sigma_c = std::max(camera_init.rms_px, 1e-3),
         sigma_p = std::max(projector_init.rms_px, 1e-3);
  double sigma_used_c = sigma_c, sigma_used_p = sigma_p;
  std::vector<std::pair<ceres::ResidualBlockId, ceres::ResidualBlockId>> blocks;
  std::unique_ptr<ceres::Problem> problem;
  for (int round = 0; round < 3; ++round) {
    sigma_used_c = sigma_c, sigma_used_p = sigma_p;
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    problem = std::make_unique<ceres::Problem>(problem_options);
    blocks.clear();
    for (std::size_t v = 0; v < views.size(); ++v) {
      const BoardObservation& view = views[v];
      for (std::size_t i = 0; i < view.corner.size(); ++i) {
        const auto camera_id = problem->AddResidualBlock(
            new ceres::AutoDiffCostFunction<CameraCornerCost, 2, 9, 6>(
                new CameraCornerCost{view.object[i], view.camera[i], 1 / sigma_c}),
            new ceres::HuberLoss(options.huber_sigmas), p.camera.data(), p.boards[v].data());
        const auto projector_id = problem->AddResidualBlock(
            new ceres::AutoDiffCostFunction<ProjectorCornerCost, 2, 9, 6, 9, 6>(
                new ProjectorCornerCost{view.camera[i], view.projector[i], 1 / sigma_p}),
            new ceres::HuberLoss(options.huber_sigmas), p.camera.data(), p.boards[v].data(),
            p.projector.data(), p.extrinsics.data());
        blocks.emplace_back(camera_id, projector_id);
      }
    }
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    solver.max_num_iterations = options.max_iterations;
    solver.function_tolerance = 1e-14;
    solver.gradient_tolerance = 1e-14;
    solver.parameter_tolerance = 1e-14;
    solver.num_threads = 1;
    Progress progress(say, "bundle adjustment round " + std::to_string(round + 1));
    if (options.progress) solver.callbacks.push_back(&progress);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, problem.get(), &summary);
    if (!summary.IsSolutionUsable())
      throw Error("calibration: the bundle adjustment failed: " + summary.message);
    result.initial_cost = summary.initial_cost;
    result.final_cost = summary.final_cost;
    result.iterations += int(summary.iterations.size());

    // The noise per device: the RMS of its inlier residuals, with the degrees of freedom the fit
    // took out (parameters shared out by residual count).
    double sum_c = 0, sum_p = 0;
    int n_c = 0, n_p = 0;
    for (const auto& [camera_id, projector_id] : blocks) {
      double rc[2], rp[2];
      problem->EvaluateResidualBlock(camera_id, false, nullptr, rc, nullptr);
      problem->EvaluateResidualBlock(projector_id, false, nullptr, rp, nullptr);
      if (std::hypot(rc[0], rc[1]) < options.outlier_sigmas)
        sum_c += rc[0] * rc[0] + rc[1] * rc[1], n_c += 2;
      if (std::hypot(rp[0], rp[1]) < options.outlier_sigmas)
        sum_p += rp[0] * rp[0] + rp[1] * rp[1], n_p += 2;
    }
    const double parameters = 24 + 6.0 * double(views.size());
    const double dof = std::max(1.0, 1 - parameters / double(n_c + n_p));
    sigma_c *= std::sqrt(sum_c / std::max(1, n_c) / dof);
    sigma_p *= std::sqrt(sum_p / std::max(1, n_p) / dof);
    say("round " + std::to_string(round + 1) + ": noise camera " + std::to_string(sigma_c) +
        " px, projector " + std::to_string(sigma_p) + " px");
  }
  // Every residual block carries the weights of the last round (sigma_used); the noise estimate
  // after it is reported beside, and agrees once the rounds have settled.
  result.camera_sigma_px = sigma_used_c;
  result.projector_sigma_px = sigma_used_p;
  say("noise after the last round: camera " + std::to_string(sigma_c) + " px, projector " +
      std::to_string(sigma_p) + " px (the weights used: " + std::to_string(sigma_used_c) + ", " +
      std::to_string(sigma_used_p) + ")");

  // The residual report, in pixels (observed minus predicted).
  double sum_c = 0, sum_p = 0;
  int used = 0;
  std::size_t at = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    ViewResidual report{views[v].name, int(views[v].corner.size()), 0, 0, 0, false};
    double view_c = 0, view_p = 0, normalised = 0;
    for (std::size_t i = 0; i < views[v].corner.size(); ++i, ++at) {
      double rc[2], rp[2];
      problem->EvaluateResidualBlock(blocks[at].first, false, nullptr, rc, nullptr);
      problem->EvaluateResidualBlock(blocks[at].second, false, nullptr, rp, nullptr);
      CornerResidual corner;
      corner.view = int(v);
      corner.corner = views[v].corner[i];
      corner.camera_px = -Eigen::Vector2d(rc[0], rc[1]) * sigma_used_c;
      corner.projector_px = -Eigen::Vector2d(rp[0], rp[1]) * sigma_used_p;
      corner.outlier = std::hypot(rc[0], rc[1]) > options.outlier_sigmas ||
                       std::hypot(rp[0], rp[1]) > options.outlier_sigmas;
      report.outlier_corners += corner.outlier;
      view_c += corner.camera_px.squaredNorm();
      view_p += corner.projector_px.squaredNorm();
      normalised += rc[0] * rc[0] + rc[1] * rc[1] + rp[0] * rp[0] + rp[1] * rp[1];
      if (!corner.outlier)
        sum_c += corner.camera_px.squaredNorm(), sum_p += corner.projector_px.squaredNorm(), ++used;
      result.corners.push_back(corner);
    }
    const double n = double(views[v].corner.size());
    report.camera_rms_px = std::sqrt(view_c / (2 * n));
    report.projector_rms_px = std::sqrt(view_p / (2 * n));
    report.outlier = std::sqrt(normalised / (4 * n)) > options.outlier_view_rms ||
                     report.outlier_corners > 0.1 * n;
    result.views.push_back(report);
    result.board_to_camera.push_back(fromBlock(p.boards[v]));
  }

  // The covariance of the rig's parameters; the board poses are marginalised.
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance covariance(covariance_options);
  const std::vector<const double*> rig_blocks = {p.camera.data(), p.projector.data(),
                                                 p.extrinsics.data()};
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t b = a; b < 3; ++b) pairs.emplace_back(rig_blocks[a], rig_blocks[b]);
  if (!covariance.Compute(pairs, problem.get()))
    throw Error("calibration: the covariance could not be computed (a degenerate capture?)");
  const int offset[3] = {0, 9, 18}, size[3] = {9, 9, 6};
  for (int a = 0; a < 3; ++a)
    for (int b = a; b < 3; ++b) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> block(size[a],
                                                                                   size[b]);
      covariance.GetCovarianceBlock(rig_blocks[std::size_t(a)], rig_blocks[std::size_t(b)],
                                    block.data());
      result.covariance.block(offset[a], offset[b], size[a], size[b]) = block;
      result.covariance.block(offset[b], offset[a], size[b], size[a]) = block.transpose();
    }

  // The solution.
  CameraIntrinsics camera_like{camera_width, camera_height, 1, 1, 0, 0, {}};
  CameraIntrinsics projector_like{projector_width, projector_height, 1, 1, 0, 0, {}};
  const CameraIntrinsics camera = fromBlock(p.camera, camera_like);
  const CameraIntrinsics projector = fromBlock(p.projector, projector_like);
  result.rig.camera = CameraModel::shared(camera);
  result.rig.projector.intrinsics = projector;
  result.rig.camera_to_projector = fromBlock(p.extrinsics);
  result.rig.validate("calibration result");

  Vector24 theta;
  for (int i = 0; i < 9; ++i)
    theta[i] = p.camera[std::size_t(i)], theta[9 + i] = p.projector[std::size_t(i)];
  for (int i = 0; i < 6; ++i) theta[18 + i] = p.extrinsics[std::size_t(i)];
  const Eigen::Matrix<double, 24, 24>& cov = result.covariance;
  const auto sigma = [&](int i) { return std::sqrt(std::max(0.0, cov(i, i))); };
  const auto intrinsicSigma = [&](int o) {
    return IntrinsicsSigma{sigma(o),
                           sigma(o + 1),
                           sigma(o + 2),
                           sigma(o + 3),
                           {sigma(o + 4), sigma(o + 5), sigma(o + 6), sigma(o + 7), sigma(o + 8)}};
  };
  RigUncertainty u;
  u.camera = intrinsicSigma(0);
  u.projector = intrinsicSigma(9);
  // A small rotation dr applied after camera_to_projector's R: the axis-angle's Jacobian maps the
  // covariance of the axis-angle into that of dr.
  const auto rotation_of = [&](const Vector24& t) {
    const Pose c2p = Pose::fromAxisAngle(t.segment<3>(18), t.segment<3>(21));
    const Eigen::AngleAxisd delta(c2p.rotation *
                                  result.rig.camera_to_projector.rotation.transpose());
    return Eigen::Vector3d(delta.angle() * delta.axis());
  };
  const Eigen::Matrix<double, 3, 24> jr = jacobian<3>(theta, rotation_of);
  u.rotation_rad = (jr * cov * jr.transpose()).diagonal().cwiseMax(0).cwiseSqrt();
  u.translation_mm = {sigma(21), sigma(22), sigma(23)};
  const Eigen::Vector3d t = result.rig.camera_to_projector.translation;
  const Eigen::Vector3d g = t.normalized();
  u.baseline_mm = std::sqrt(std::max(0.0, g.dot(cov.block<3, 3>(21, 21) * g)));
  u.camera_rms_px = std::sqrt(sum_c / (2.0 * std::max(1, used)));
  u.projector_rms_px = std::sqrt(sum_p / (2.0 * std::max(1, used)));
  u.views = int(views.size());
  u.corners = int(result.corners.size());

  std::vector<double> distances;
  for (const Pose& pose : result.board_to_camera) distances.push_back(pose.translation.z());
  std::nth_element(distances.begin(), distances.begin() + long(distances.size() / 2),
                   distances.end());
  u.working_distance_mm = options.working_distance_mm > 0 ? options.working_distance_mm
                                                          : distances[distances.size() / 2];

  // The maps: at each sampled camera pixel the point at the working distance, its projection
  // into each device and its triangulated depth, each as a function of the 24 parameters.
  result.map_step = 32;
  const int mw = (camera_width - 1) / result.map_step + 1,
            mh = (camera_height - 1) / result.map_step + 1;
  result.camera_projection_px = Grid<float>(mw, mh);
  result.projector_projection_px = Grid<float>(mw, mh);
  result.depth_mm = Grid<float>(mw, mh);
  for (int j = 0; j < mh; ++j)
    for (int i = 0; i < mw; ++i) {
      const Eigen::Vector2d pixel(i * result.map_step, j * result.map_step);
      const Eigen::Vector3d point = camera.unproject(pixel, u.working_distance_mm);
      const Eigen::Vector2d projector_pixel = projectInto(theta, point);
      const auto camera_projection = [&](const Vector24& t) {
        Eigen::Vector2d px;
        projectPoint(t.data(), point.data(), px.data());
        return px;
      };
      const auto projector_projection = [&](const Vector24& t) { return projectInto(t, point); };
      const auto depth = [&](const Vector24& t) {
        return Eigen::Matrix<double, 1, 1>(triangulate(t, pixel, projector_pixel));
      };
      const Eigen::Matrix<double, 2, 24> jc = jacobian<2>(theta, camera_projection);
      const Eigen::Matrix<double, 2, 24> jp = jacobian<2>(theta, projector_projection);
      const Eigen::Matrix<double, 1, 24> jd = jacobian<1>(theta, depth);
      result.camera_projection_px(i, j) = float(std::sqrt((jc * cov * jc.transpose()).trace()));
      result.projector_projection_px(i, j) = float(std::sqrt((jp * cov * jp.transpose()).trace()));
      result.depth_mm(i, j) = float(std::sqrt((jd * cov * jd.transpose())(0, 0)));
      u.camera_projection_px =
          std::max(u.camera_projection_px, double(result.camera_projection_px(i, j)));
      u.projector_projection_px =
          std::max(u.projector_projection_px, double(result.projector_projection_px(i, j)));
      u.depth_mm = std::max(u.depth_mm, double(result.depth_mm(i, j)));
    }
  result.rig.uncertainty = u;
  return result;
}

}  // namespace gridscan::calib
