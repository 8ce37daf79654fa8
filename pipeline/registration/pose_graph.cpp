#include "pipeline/registration/pose_graph.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>

#include "pipeline/core/error.h"

namespace gridscan {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// The Cauchy loss's scale comes down by this factor per solve (see solvePoseGraph).
constexpr double kScaleStep = 10;
// The Cauchy solves start at most at 10^kMaxScaleStages times loss_scale.
constexpr int kMaxScaleStages = 9;

std::string edgeName(std::size_t k, const PoseGraphEdge& e) {
  return "edge " + std::to_string(k) + " (view " + std::to_string(e.source) + " to " +
         std::to_string(e.target) + ")";
}

// The edge's residual at the poses: r, the rotation vector and translation of
// E = target^-1 * source * measured^-1, whitened, and E's size.
EdgeResidual edgeResidual(const PoseGraphEdge& edge, const Pose& source, const Pose& target,
                          const Matrix6& sqrt_information) {
  const Pose e = target.inverse() * source * edge.source_to_target.inverse();
  const Eigen::AngleAxisd turn(e.rotation);
  Vector6 r;
  r.head<3>() = turn.angle() * turn.axis();
  r.tail<3>() = e.translation;
  return {turn.angle() * 180 / std::numbers::pi, (e * edge.report_point - edge.report_point).norm(),
          (sqrt_information * r).norm()};
}

// The whitened residual of one edge over the two nodes' blocks: an Eigen quaternion (x, y, z, w)
// and a translation each, source then target.
struct EdgeCost {
  Eigen::Quaterniond measured_inverse_rotation;
  Eigen::Vector3d measured_inverse_translation;
  Matrix6 sqrt_information;

  template <typename T>
  bool operator()(const T* source_q, const T* source_t, const T* target_q, const T* target_t,
                  T* out) const {
    using Vector3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> qs(source_q), qt(target_q);
    const Eigen::Map<const Vector3> ts(source_t), tt(target_t);
    // E = target^-1 * source * measured^-1, composed left to right.
    const Eigen::Quaternion<T> q_relative = qt.conjugate() * qs;
    const Vector3 t_relative = qt.conjugate() * (ts - tt);
    const Eigen::Quaternion<T> q_e = q_relative * measured_inverse_rotation.cast<T>();
    const Vector3 t_e = q_relative * measured_inverse_translation.cast<T>() + t_relative;
    const std::array<T, 4> wxyz = {q_e.w(), q_e.x(), q_e.y(), q_e.z()};
    Eigen::Matrix<T, 6, 1> r;
    ceres::QuaternionToAngleAxis(wxyz.data(), r.data());
    r.template tail<3>() = t_e;
    Eigen::Map<Eigen::Matrix<T, 6, 1>> whitened(out);
    whitened = sqrt_information.cast<T>() * r;
    return true;
  }
};

void validate(const std::vector<PoseGraphNode>& nodes, const std::vector<PoseGraphEdge>& edges,
              const PoseGraphOptions& options, std::map<int, std::size_t>& index) {
  auto fail = [](const std::string& what) { throw Error("pose graph: " + what); };
  if (nodes.empty()) fail("no views");
  if (!(options.loss_scale > 0) || !std::isfinite(options.loss_scale))
    fail("loss_scale must be positive and finite");
  if (options.max_iterations < 1) fail("max_iterations must be at least 1");
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    const std::string view = "view " + std::to_string(nodes[k].view);
    if (!index.emplace(nodes[k].view, k).second) fail(view + " is given twice");
    if (!nodes[k].camera_to_world.isRigid()) fail(view + "'s pose is not a rigid transform");
  }
  if (options.fixed_view && !index.contains(*options.fixed_view))
    fail("the fixed view " + std::to_string(*options.fixed_view) + " is not in the graph");
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const PoseGraphEdge& e = edges[k];
    const std::string name = edgeName(k, e);
    for (int view : {e.source, e.target})
      if (!index.contains(view))
        fail(name + " names view " + std::to_string(view) + ", which is not in the graph");
    if (e.source == e.target) fail(name + " joins a view to itself");
    if (!e.source_to_target.isRigid()) fail(name + ": the measurement is not a rigid transform");
    if (!e.report_point.allFinite()) fail(name + ": the report point is not finite");
    if (!e.information.allFinite()) fail(name + ": the information matrix has a non-finite entry");
    // Symmetric to within float sums' rounding (ICP's are), the symmetric part being used.
    const double largest = e.information.cwiseAbs().maxCoeff();
    if ((e.information - e.information.transpose()).cwiseAbs().maxCoeff() > 1e-6 * largest)
      fail(name + ": the information matrix is not symmetric");
    const double smallest =
        Eigen::SelfAdjointEigenSolver<Matrix6>(e.information, Eigen::EigenvaluesOnly)
            .eigenvalues()(0);
    if (!(smallest > 0)) {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%.3g", smallest);
      fail(name + ": the information matrix is not positive definite (smallest eigenvalue " +
           buffer + ")");
    }
  }
}

// The views no chain of edges joins to node `fixed`, by name.
std::vector<int> cutOff(const std::vector<PoseGraphNode>& nodes,
                        const std::vector<PoseGraphEdge>& edges,
                        const std::map<int, std::size_t>& index, std::size_t fixed) {
  std::vector<bool> reached(nodes.size(), false);
  reached[fixed] = true;
  // Edges are few: sweep them until nothing new is reached.
  for (bool grew = true; grew;) {
    grew = false;
    for (const PoseGraphEdge& e : edges) {
      const std::size_t s = index.at(e.source), t = index.at(e.target);
      if (reached[s] != reached[t]) reached[s] = reached[t] = grew = true;
    }
  }
  std::vector<int> out;
  for (std::size_t k = 0; k < nodes.size(); ++k)
    if (!reached[k]) out.push_back(nodes[k].view);
  return out;
}

// The nodes' parameter blocks, which the solves share.
struct Blocks {
  std::vector<Eigen::Quaterniond> rotation;
  std::vector<Eigen::Vector3d> translation;

  Pose pose(std::size_t k) const {
    return {rotation[k].normalized().toRotationMatrix(), translation[k]};
  }
};

struct Solve {
  std::unique_ptr<ceres::Problem> problem;
  ceres::Solver::Summary summary;
};

// One solve of the graph from the blocks as they are, with the Cauchy loss of scale `scale`, or
// none when it is 0.
Solve solveOnce(Blocks& blocks, const std::vector<PoseGraphEdge>& edges,
                const std::vector<Matrix6>& sqrt_information,
                const std::map<int, std::size_t>& index, std::size_t fixed, double scale,
                int max_iterations) {
  Solve s;
  s.problem = std::make_unique<ceres::Problem>();
  for (std::size_t k = 0; k < blocks.rotation.size(); ++k) {
    s.problem->AddParameterBlock(blocks.rotation[k].coeffs().data(), 4,
                                 new ceres::EigenQuaternionManifold);
    s.problem->AddParameterBlock(blocks.translation[k].data(), 3);
  }
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const PoseGraphEdge& e = edges[k];
    const Pose inverse = e.source_to_target.inverse();
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 6, 4, 3, 4, 3>(new EdgeCost{
        Eigen::Quaterniond(inverse.rotation), inverse.translation, sqrt_information[k]});
    const std::size_t i = index.at(e.source), j = index.at(e.target);
    s.problem->AddResidualBlock(cost, scale > 0 ? new ceres::CauchyLoss(scale) : nullptr,
                                blocks.rotation[i].coeffs().data(), blocks.translation[i].data(),
                                blocks.rotation[j].coeffs().data(), blocks.translation[j].data());
  }
  s.problem->SetParameterBlockConstant(blocks.rotation[fixed].coeffs().data());
  s.problem->SetParameterBlockConstant(blocks.translation[fixed].data());
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = max_iterations;
  // Whitened costs: the tolerances are relative, and a converged graph's cost is a few units per
  // edge, so these stop well below the measurements' noise.
  solver.function_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solve(solver, s.problem.get(), &s.summary);
  return s;
}

// Per edge, the root of E|whitened r|^2 at the solution under Gaussian measurement errors: the
// whitened residual is (I - A (A^T A)^-1 A^T) times a unit normal vector, so its expected square
// is the trace of that projection's block of the edge.
std::vector<double> expectedResiduals(ceres::Problem& problem, Blocks& blocks, std::size_t fixed,
                                      std::size_t edge_count) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.apply_loss_function = false;
  for (std::size_t k = 0; k < blocks.rotation.size(); ++k)
    if (k != fixed) {
      evaluate.parameter_blocks.push_back(blocks.rotation[k].coeffs().data());
      evaluate.parameter_blocks.push_back(blocks.translation[k].data());
    }
  std::vector<double> out(edge_count, 0.0);
  if (evaluate.parameter_blocks.empty()) return out;
  ceres::CRSMatrix crs;
  problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int at = crs.rows[std::size_t(row)]; at < crs.rows[std::size_t(row) + 1]; ++at)
      a(row, crs.cols[std::size_t(at)]) = crs.values[std::size_t(at)];
  const Eigen::MatrixXd p =
      (a.transpose() * a).ldlt().solve(Eigen::MatrixXd::Identity(crs.num_cols, crs.num_cols));
  for (std::size_t k = 0; k < edge_count; ++k) {
    const auto rows = a.middleRows(Eigen::Index(6 * k), 6);
    out[k] = std::sqrt(std::max(0.0, 6 - (rows * p * rows.transpose()).trace()));
  }
  return out;
}

}  // namespace

PoseGraphResult solvePoseGraph(const std::vector<PoseGraphNode>& nodes,
                               const std::vector<PoseGraphEdge>& edges,
                               const PoseGraphOptions& options) {
  std::map<int, std::size_t> index;
  validate(nodes, edges, options, index);
  const std::size_t fixed = options.fixed_view ? index.at(*options.fixed_view) : 0;
  if (const std::vector<int> cut = cutOff(nodes, edges, index, fixed); !cut.empty()) {
    std::string views;
    for (int view : cut) views += (views.empty() ? "" : ", ") + std::to_string(view);
    throw Error("pose graph: view" + std::string(cut.size() > 1 ? "s " : " ") + views +
                (cut.size() > 1 ? " are" : " is") + " joined to the fixed view " +
                std::to_string(nodes[fixed].view) + " by no chain of edges");
  }
  std::vector<Matrix6> sqrt_information;
  for (const PoseGraphEdge& e : edges)
    sqrt_information.push_back(
        Eigen::LLT<Matrix6>((e.information + e.information.transpose()) / 2).matrixU());

  Blocks blocks;
  for (const PoseGraphNode& n : nodes) {
    blocks.rotation.emplace_back(n.camera_to_world.rotation);
    blocks.translation.push_back(n.camera_to_world.translation);
  }
  PoseGraphResult result;
  auto whitenedMax = [&] {
    double largest = 0;
    for (std::size_t k = 0; k < edges.size(); ++k) {
      const PoseGraphEdge& e = edges[k];
      largest = std::max(largest, edgeResidual(e, blocks.pose(index.at(e.source)),
                                               blocks.pose(index.at(e.target)), sqrt_information[k])
                                      .whitened);
    }
    return largest;
  };
  // The Cauchy loss is not convex: from a start that a bad edge has bent (the chain through it),
  // the edges that disagree with the bend would already sit where their weight has faded, and the
  // solve would keep the bend. So least squares first, which spreads every error over the graph,
  // then the loss from a scale at which every residual is still nearly quadratic, down by
  // kScaleStep per solve to loss_scale: each solve starts where the edges' weights still tell
  // the consistent ones from the odd one out.
  Solve last = solveOnce(blocks, edges, sqrt_information, index, fixed, 0, options.max_iterations);
  result.converged = last.summary.termination_type == ceres::CONVERGENCE;
  result.iterations = int(last.summary.iterations.size());
  result.stages = 1;
  if (options.loss == PoseGraphLoss::kCauchy && !edges.empty()) {
    const double largest = whitenedMax();
    int stages = 0;
    while (stages < kMaxScaleStages && options.loss_scale * std::pow(kScaleStep, stages) < largest)
      ++stages;
    for (int k = stages; k >= 0; --k) {
      last = solveOnce(blocks, edges, sqrt_information, index, fixed,
                       options.loss_scale * std::pow(kScaleStep, k), options.max_iterations);
      result.converged = result.converged && last.summary.termination_type == ceres::CONVERGENCE;
      result.iterations += int(last.summary.iterations.size());
      ++result.stages;
    }
  }
  result.initial_cost = last.summary.initial_cost;
  result.final_cost = last.summary.final_cost;
  result.report = last.summary.BriefReport();

  for (std::size_t k = 0; k < nodes.size(); ++k) result.camera_to_world.push_back(blocks.pose(k));
  const std::vector<double> expected =
      expectedResiduals(*last.problem, blocks, fixed, edges.size());
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const PoseGraphEdge& e = edges[k];
    const std::size_t i = index.at(e.source), j = index.at(e.target);
    PoseGraphEdgeReport report{e.source, e.target, {}, {}, expected[k], 1};
    report.before =
        edgeResidual(e, nodes[i].camera_to_world, nodes[j].camera_to_world, sqrt_information[k]);
    report.after =
        edgeResidual(e, result.camera_to_world[i], result.camera_to_world[j], sqrt_information[k]);
    if (options.loss == PoseGraphLoss::kCauchy) {
      const double a2 = options.loss_scale * options.loss_scale;
      report.weight = 1 / (1 + report.after.whitened * report.after.whitened / a2);
    }
    result.edges.push_back(report);
  }
  return result;
}

}  // namespace gridscan
