// Global alignment of N views: a pose graph solved in Ceres (built apart from gridscan_pipeline,
// in gridscan_alignment, because the pipeline-only cross build has no Ceres).
//
// Nodes are views with their camera_to_world poses, one of them held fixed (the world frame);
// edges are pairwise measurements source_to_target (alignPair's) with their information matrix.
// An edge's error is E = target^-1 * source * measured^-1, a motion of the target camera's frame
// that is the identity when the poses agree with the measurement; its residual is the rotation
// vector and translation of E, r = (rx, ry, rz, tx, ty, tz) (radians, mm), ICP's left
// perturbation (icp.h), whitened by the information matrix's square root, so that an edge costs
// r^T information r / 2. A robust loss on that whitened norm keeps one bad pair from dragging
// the rest.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/core/pose.h"

namespace gridscan {

struct PoseGraphNode {
  int view = 0;          // the name errors and reports use; unique in a graph
  Pose camera_to_world;  // the start
};

struct PoseGraphEdge {
  int source = 0, target = 0;  // views
  Pose source_to_target;       // the measurement
  // The inverse covariance of r (radians and mm, about the target camera's origin): finite,
  // positive definite, symmetric to within 1e-6 of its largest entry (the symmetric part is used).
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
  // Where the translation part of a residual is reported, in the target camera's frame: the
  // camera centre unless told (view_alignment.h puts it at the source's centroid).
  Eigen::Vector3d report_point = Eigen::Vector3d::Zero();
};

enum class PoseGraphLoss {
  kNone,  // least squares
  // rho(s) = a^2 log(1 + s / a^2) on s = |whitened r|^2: a wrong edge's pull fades as a^2 / |r|.
  kCauchy,
};

struct PoseGraphOptions {
  // The view held at its start pose; the first node's when empty.
  std::optional<int> fixed_view;
  PoseGraphLoss loss = PoseGraphLoss::kCauchy;
  // a, in standard deviations of the whitened residual's norm: an edge whose measurement agrees
  // with its covariance has |whitened r|^2 about 6 (a chi-square of 6 degrees of freedom), and
  // ICP's covariance was measured to be up to 2x short of its errors (docs/registration.md), so a
  // consistent edge keeps a weight 1 / (1 + s / a^2) above 0.7 at a = 10.
  double loss_scale = 10;
  // Ceres's iterations at most, per solve (the Cauchy loss is reached in stages: pose_graph.cpp).
  int max_iterations = 100;
};

// One edge's residual at a set of poses.
struct EdgeResidual {
  double degrees = 0;   // the rotation of E
  double mm = 0;        // |E p - p| at the edge's report_point p
  double whitened = 0;  // |whitened r|, in standard deviations
};

struct PoseGraphEdgeReport {
  int source = 0, target = 0;
  EdgeResidual before, after;  // at the start poses and at the solution
  // The root of E|whitened r|^2 after the solve if every measurement's error were Gaussian with
  // its covariance: the edge's share of the graph's redundancy, 6 - trace(A_e (A^T A)^-1 A_e^T)
  // for the whitened Jacobian A at the solution (rows A_e of this edge). 0 for an edge that
  // nothing else checks (a tree's); sqrt(6 / n) for each of a loop's n edges when the loop is
  // symmetric (a turntable's, with the same covariance in each target frame): the loop's 6
  // redundant degrees of freedom shared out.
  double expected = 0;
  double weight = 1;  // the robust loss's weight rho'(s) at the solution
};

struct PoseGraphResult {
  std::vector<Pose> camera_to_world;       // per node, in the nodes' order
  std::vector<PoseGraphEdgeReport> edges;  // in the edges' order
  // Ceres's summary: converged is every solve's termination by its tolerances, iterations their
  // sum, the costs the final objective's (sum of rho(s) / 2) at the start of its solve and at
  // the end.
  bool converged = false;
  int iterations = 0;
  int stages = 0;  // solves: 1 for least squares, more while the Cauchy scale comes down
  double initial_cost = 0, final_cost = 0;
  std::string report;  // Ceres's brief report of the last solve
};

// Solves the graph (gridscan::Error, naming the view or edge, for a duplicate view, an edge naming
// a view not in the graph or joining a view to itself, a non-finite, asymmetric or not positive
// definite information matrix, invalid options, or a graph not connected: the views cut off
// from the fixed one are named).
PoseGraphResult solvePoseGraph(const std::vector<PoseGraphNode>& nodes,
                               const std::vector<PoseGraphEdge>& edges,
                               const PoseGraphOptions& options = {});

}  // namespace gridscan
