// The pose graph (pipeline/registration/pose_graph.h) and the N-view alignment on it
// (view_alignment.h), on the simulator's `part` turntable: 8 views 45 degrees apart, truth poses
// from the simulator. The graph's own tests use synthetic edges, the truth's relative poses with
// errors drawn from their covariances, which makes them cheap and their statistics exact; the
// alignment's tests run ICP on rendered views with the decoder's depth noise.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/registration/pose_graph.h"
#include "pipeline/registration/view_alignment.h"
#include "sim/scene/named_scenes.h"
#include "tests/pipeline/icp_pair.h"
#include "tests/pipeline/part_views.h"

namespace gridscan {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

std::vector<Pose> partTruthPoses() {
  return sim::namedScene("part").views;
}

// A pose error: the rotation's angle and the displacement at a point (world frame).
struct Miss {
  double degrees, mm;
};

Miss errorAt(const Pose& estimate, const Pose& truth, const Eigen::Vector3d& camera_point) {
  return {Eigen::AngleAxisd(estimate.rotation * truth.rotation.transpose()).angle() / kDegree,
          (estimate * camera_point - truth * camera_point).norm()};
}

Eigen::Matrix3d skew(const Eigen::Vector3d& c) {
  Eigen::Matrix3d m;
  m << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  return m;
}

// The synthetic edges' covariance, shaped like a pairwise ICP's: independent rotation (kSigmaRad
// per axis) and translation (kSigmaMm) about the points' centroid c, 400 mm ahead of the target
// camera; about the camera's origin the translation picks up the rotation's lever,
// v_0 = v_c + c x omega. The rotation's sigma is some 20 times ICP's on the turntable (about
// 1e-6 rad), so that the bad edge below is a modest 2600 sigmas rather than 50,000.
constexpr double kSigmaRad = 2e-5, kSigmaMm = 2e-3;
const Eigen::Vector3d kCentroid(0, 0, 400);

Matrix6 syntheticCovariance() {
  Matrix6 about_c = Matrix6::Zero();
  about_c.topLeftCorner<3, 3>().diagonal().setConstant(kSigmaRad * kSigmaRad);
  about_c.bottomRightCorner<3, 3>().diagonal().setConstant(kSigmaMm * kSigmaMm);
  Matrix6 m = Matrix6::Identity();
  m.bottomLeftCorner<3, 3>() = skew(kCentroid);
  return m * about_c * m.transpose();
}

// The edges (s, t) with s - t = 1 or 2 around the turntable (16 for 8 views): the truth's
// source_to_target times an error E^-1, E = (delta's rotation vector, delta's translation), delta
// drawn from syntheticCovariance, so that r at the truth is delta.
std::vector<PoseGraphEdge> syntheticEdges(const std::vector<Pose>& truth, std::uint32_t seed,
                                          std::vector<int> steps = {1, 2}) {
  const Matrix6 covariance = syntheticCovariance();
  const Matrix6 l = Eigen::LLT<Matrix6>(covariance).matrixL();
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<PoseGraphEdge> edges;
  const int n = int(truth.size());
  for (int step : steps)
    for (int s = 0; s < n; ++s) {
      const int t = (s - step + n) % n;
      Vector6 unit;
      for (int k = 0; k < 6; ++k) unit(k) = normal(rng);
      const Vector6 delta = l * unit;
      const Pose error = Pose::fromAxisAngle(delta.head<3>(), delta.tail<3>());
      edges.push_back({s, t,
                       error.inverse() * truth[std::size_t(t)].inverse() * truth[std::size_t(s)],
                       covariance.inverse(), kCentroid});
    }
  return edges;
}

// The nodes at the chain of the consecutive edges from view 0 at its truth: the start the
// alignment makes.
std::vector<PoseGraphNode> chainStart(const std::vector<Pose>& truth,
                                      const std::vector<PoseGraphEdge>& edges) {
  std::vector<PoseGraphNode> nodes = {{0, truth[0]}};
  for (std::size_t k = 1; k < truth.size(); ++k)
    for (const PoseGraphEdge& e : edges)
      if (e.source == int(k) && e.target == int(k) - 1)
        nodes.push_back({int(k), nodes.back().camera_to_world * e.source_to_target});
  return nodes;
}

TEST(PoseGraph, OnALoopTheGraphBeatsTheChainAndTheClosuresResidualIsAsPredicted) {
  // Least squares on a loop of 8 edges (consecutive and the closure alone), symmetric under the
  // turntable's turn: 8 x 6 residuals for 7 x 6 free parameters leave 6 degrees of freedom, an
  // equal share of 6/8 to each edge's E|whitened r|^2. Over many draws the closure's mean square
  // must match the reported `expected` squared.
  const std::vector<Pose> truth = partTruthPoses();
  PoseGraphOptions options;
  options.loss = PoseGraphLoss::kNone;
  constexpr int kDraws = 1000;
  double sum = 0, expected = 0;
  Miss chain2{0, 0}, graph2{0, 0};  // sums of the squared worst errors over the views
  for (int draw = 0; draw < kDraws; ++draw) {
    const std::vector<PoseGraphEdge> edges = syntheticEdges(truth, 100 + draw, {1});
    const std::vector<PoseGraphNode> chain = chainStart(truth, edges);
    const PoseGraphResult r = solvePoseGraph(chain, edges, options);
    ASSERT_TRUE(r.converged) << r.report;
    Miss chain_worst{0, 0}, graph_worst{0, 0};
    for (std::size_t k = 1; k < truth.size(); ++k) {
      const Miss c = errorAt(chain[k].camera_to_world, truth[k], kCentroid);
      const Miss g = errorAt(r.camera_to_world[k], truth[k], kCentroid);
      chain_worst = {std::max(chain_worst.degrees, c.degrees), std::max(chain_worst.mm, c.mm)};
      graph_worst = {std::max(graph_worst.degrees, g.degrees), std::max(graph_worst.mm, g.mm)};
    }
    chain2.degrees += chain_worst.degrees * chain_worst.degrees;
    chain2.mm += chain_worst.mm * chain_worst.mm;
    graph2.degrees += graph_worst.degrees * graph_worst.degrees;
    graph2.mm += graph_worst.mm * graph_worst.mm;
    // Edge 0 is view 0 to view 7: the loop's closure.
    ASSERT_EQ(r.edges[0].source, 0);
    ASSERT_EQ(r.edges[0].target, 7);
    sum += r.edges[0].after.whitened * r.edges[0].after.whitened;
    expected = r.edges[0].expected;
  }
  const double mean = sum / kDraws;
  // |whitened r|^2 is a sum of squared normals whose variances (at most 1) sum to m: its variance
  // is at most 2 m, the mean of kDraws at most 2 m / kDraws; within 4 of its standard deviations.
  const double m = expected * expected;
  std::printf("loop closure: mean |whitened r|^2 %.3f over %d draws, expected %.4f (6/8)\n", mean,
              kDraws, m);
  EXPECT_NEAR(m, 6.0 / 8, 1e-3);
  EXPECT_NEAR(mean, m, 4 * std::sqrt(2 * m / kDraws));
  // The chain's error walks with the view's distance from view 0 along it (7 edges' variance at
  // view 7); the graph's is largest half way round (4 x 4 / 8 = 2 edges' at view 4).
  const double rotation_ratio = std::sqrt(graph2.degrees / chain2.degrees);
  const double mm_ratio = std::sqrt(graph2.mm / chain2.mm);
  std::printf(
      "worst view's error, RMS over the draws, graph over chain: rotation %.2f, at the centroid "
      "%.2f\n",
      rotation_ratio, mm_ratio);
  EXPECT_LT(rotation_ratio, 1);
  EXPECT_LT(mm_ratio, 1);
}

TEST(PoseGraph, OneWrongEdgeIsDownWeightedAndStandsOut) {
  const std::vector<Pose> truth = partTruthPoses();
  const std::vector<PoseGraphEdge> clean = syntheticEdges(truth, 7);
  std::vector<PoseGraphEdge> bad = clean;
  // Edge 4 (view 4 to view 3), 3 degrees off about the points' centroid.
  const Pose turn{Eigen::AngleAxisd(3 * kDegree, Eigen::Vector3d(1, 2, 3).normalized()).matrix(),
                  Eigen::Vector3d::Zero()};
  const Pose about_centroid{turn.rotation, kCentroid - turn.rotation * kCentroid};
  bad[4].source_to_target = about_centroid * bad[4].source_to_target;
  ASSERT_EQ(bad[4].source, 4);
  ASSERT_EQ(bad[4].target, 3);
  std::vector<PoseGraphEdge> without = clean;
  without.erase(without.begin() + 4);

  PoseGraphOptions least_squares;
  least_squares.loss = PoseGraphLoss::kNone;
  const PoseGraphResult reference =
      solvePoseGraph(chainStart(truth, clean), without, least_squares);
  const PoseGraphResult robust = solvePoseGraph(chainStart(truth, bad), bad);
  const PoseGraphResult plain = solvePoseGraph(chainStart(truth, bad), bad, least_squares);
  ASSERT_TRUE(reference.converged && robust.converged && plain.converged) << robust.report;
  std::printf("robust: %d solves, %d iterations, cost %.4g -> %.4g\n", robust.stages,
              robust.iterations, robust.initial_cost, robust.final_cost);

  // With the bad edge down-weighted, every pose is where the other edges alone put it, to within
  // what the bad edge's faded pull (a^2 / |r| = 100 / ~2600 sigmas at the end) and the Cauchy
  // weights of the good edges (0.93 to 1 for |r| of 0 to 2.7 sigmas) can move it: a small fraction
  // of one edge's sigma. Least squares spreads the 3 degrees over the graph instead.
  double robust_worst_mm = 0, plain_worst_deg = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const Miss e = errorAt(robust.camera_to_world[k], reference.camera_to_world[k], kCentroid);
    const Miss p = errorAt(plain.camera_to_world[k], reference.camera_to_world[k], kCentroid);
    robust_worst_mm = std::max(robust_worst_mm, e.mm);
    plain_worst_deg = std::max(plain_worst_deg, p.degrees);
    EXPECT_LT(e.degrees * kDegree, 0.2 * kSigmaRad) << "view " << k;
    EXPECT_LT(e.mm, 0.2 * kSigmaMm) << "view " << k;
  }
  std::printf(
      "one edge 3 deg off: robust poses within %.2e mm of the clean graph's (edge sigma %.0e mm); "
      "least squares moves them by up to %.3f deg\n",
      robust_worst_mm, kSigmaMm, plain_worst_deg);
  EXPECT_GT(plain_worst_deg, 0.1);

  // The bad edge keeps its 3 degrees; every other edge's residual stays within a few of its
  // sigmas (a chi-square of at most 6 degrees of freedom, 5.4 sigmas at 1 in 10^5).
  double others = 0;
  for (std::size_t k = 0; k < bad.size(); ++k)
    if (k != 4) others = std::max(others, robust.edges[k].after.whitened);
  const PoseGraphEdgeReport& wrong = robust.edges[4];
  std::printf(
      "bad edge: before %.3f deg %.3f mm, after %.4f deg %.3f mm, %.0f sigmas, weight %.2e; "
      "the others at most %.2f sigmas\n",
      wrong.before.degrees, wrong.before.mm, wrong.after.degrees, wrong.after.mm,
      wrong.after.whitened, wrong.weight, others);
  // Within 5 of the edge's rotation sigmas (per axis kSigmaRad).
  EXPECT_NEAR(wrong.after.degrees, 3, 5 * std::sqrt(3.0) * kSigmaRad / kDegree);
  EXPECT_LT(wrong.weight, 0.01);
  EXPECT_LT(others, 5.4);
  EXPECT_GT(wrong.after.whitened, 100 * others);
}

TEST(PoseGraph, BadGraphsAreErrorsThatNameTheViewOrEdge) {
  const std::vector<Pose> truth = partTruthPoses();
  const std::vector<PoseGraphEdge> edges = syntheticEdges(truth, 3, {1});
  const std::vector<PoseGraphNode> nodes = chainStart(truth, edges);
  auto message = [&](const std::vector<PoseGraphNode>& n, const std::vector<PoseGraphEdge>& e,
                     const PoseGraphOptions& o = {}) {
    try {
      solvePoseGraph(n, e, o);
    } catch (const Error& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  auto expectMessage = [](const std::string& got, const std::string& part) {
    EXPECT_NE(got.find(part), std::string::npos) << got;
  };
  {
    std::vector<PoseGraphEdge> e = edges;
    e[2].target = 9;
    expectMessage(message(nodes, e),
                  "edge 2 (view 2 to 9) names view 9, which is not in the graph");
  }
  {
    // Without the edges 3 -> 2 and 6 -> 5, views 3, 4 and 5 are cut off from view 0.
    std::vector<PoseGraphEdge> e;
    for (const PoseGraphEdge& edge : edges)
      if (!(edge.source == 3 || edge.source == 6)) e.push_back(edge);
    expectMessage(message(nodes, e), "views 3, 4, 5 are joined to the fixed view 0 by no chain");
  }
  {
    std::vector<PoseGraphEdge> e = edges;
    e[5].information(1, 1) = std::nan("");
    expectMessage(message(nodes, e),
                  "edge 5 (view 5 to 4): the information matrix has a non-finite");
  }
  {
    std::vector<PoseGraphEdge> e = edges;
    e[1].information = Matrix6::Identity();
    e[1].information(3, 3) = 0;
    expectMessage(message(nodes, e),
                  "edge 1 (view 1 to 0): the information matrix is not positive");
    e[1].information(3, 3) = -1;
    expectMessage(message(nodes, e),
                  "edge 1 (view 1 to 0): the information matrix is not positive");
    e[1].information = Matrix6::Identity();
    e[1].information(0, 1) = 0.5;
    expectMessage(message(nodes, e),
                  "edge 1 (view 1 to 0): the information matrix is not symmetric");
  }
  {
    std::vector<PoseGraphEdge> e = edges;
    e[3].target = 3;
    expectMessage(message(nodes, e), "edge 3 (view 3 to 3) joins a view to itself");
  }
  {
    std::vector<PoseGraphNode> n = nodes;
    n[6].view = 2;
    expectMessage(message(n, edges), "view 2 is given twice");
  }
  PoseGraphOptions fixed;
  fixed.fixed_view = 12;
  expectMessage(message(nodes, edges, fixed), "the fixed view 12 is not in the graph");
  PoseGraphOptions scale;
  scale.loss_scale = 0;
  expectMessage(message(nodes, edges, scale), "loss_scale must be positive");
}

TEST(ViewAlignment, BadInputIsAnErrorBeforeAnyPairIsAligned) {
  // Empty patches of a small camera: the checks come before the pyramids.
  const auto camera = CameraModel::shared(
      {.width = 16, .height = 12, .fx = 20, .fy = 20, .cx = 8, .cy = 6, .distortion = {}});
  std::vector<DepthPatch> patches(2, DepthPatch(camera));
  patches[1].metadata().view = 1;
  auto message = [&](std::vector<DepthPatch> p, const ViewAlignmentOptions& o) {
    try {
      alignViews(p, o);
    } catch (const Error& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({patches[0]}, {}), "view alignment: needs at least 2 views, not 1");
  EXPECT_EQ(message({patches[0], patches[0]}, {}), "view alignment: view 0 is given twice");
  ViewAlignmentOptions o;
  o.guessed_overlap_distance = 0;
  EXPECT_EQ(message(patches, o), "view alignment: guessed_overlap_distance must be positive");
  o = {};
  o.min_residual_sigma = 0;
  EXPECT_EQ(message(patches, o), "view alignment: min_residual_sigma must be positive and finite");
  o = {};
  o.min_guessed_overlap = -1;
  EXPECT_EQ(message(patches, o), "view alignment: min_guessed_overlap must not be negative");
}

// ICP on the rendered views with the decoder's noise; view 0 at its truth, the others' guesses
// 2 degrees and 5 mm off about the turntable's centre (the world origin).
std::vector<DepthPatch> noisyViews(int count, std::vector<Pose>& truth) {
  std::vector<DepthPatch> patches = testing::partTruthViews(count);
  const auto directions = startDirections(count);
  for (std::size_t k = 0; k < patches.size(); ++k) {
    truth.push_back(patches[k].pose());
    DepthPatch p = noisy(patches[k], 0.025, 2 * k + 1);
    p.metadata().view = std::uint32_t(k);
    if (k > 0) {
      const auto& [axis, shift] = directions[k];
      p.setPose(perturbed(truth.back(), Eigen::Vector3d::Zero(), axis, 2, shift, 5));
    }
    patches[k] = std::move(p);
  }
  return patches;
}

Eigen::Vector3d centroidOf(const DepthPatch& p) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (int v = 0; v < p.height(); ++v)
    for (int u = 0; u < p.width(); ++u)
      if (p.valid(u, v)) sum += p.point(u, v).cast<double>(), ++n;
  return sum / double(n);
}

TEST(ViewAlignment, OnTheNoisyTurntableTheGraphSpreadsTheMisclosureAsTheCovariancesPredict) {
  std::vector<Pose> truth;
  std::vector<DepthPatch> patches = noisyViews(8, truth);
  ViewAlignmentOptions options;
  options.icp.threads = 2;
  options.icp.levels[0].iterations = 30;
  std::size_t calls = 0;
  options.progress = [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_EQ(done, calls);
    EXPECT_GE(total, done);
  };
  std::vector<Eigen::Vector3d> centroids;
  for (const DepthPatch& p : patches) centroids.push_back(centroidOf(p));
  const ViewAlignment a = alignViews(patches, options);
  EXPECT_EQ(calls, a.pairs.size());
  const AlignedPair* loop = nullptr;
  for (const AlignedPair& p : a.pairs) {
    std::printf("  %s view %d to %d: guessed overlap %.2f, %s\n", p.why, p.source_view,
                p.target_view, p.guessed_overlap,
                p.icp.converged() ? "converged" : p.icp.message.c_str());
    if (std::string(p.why) == "loop") loop = &p;
  }
  ASSERT_TRUE(a.graph.converged) << a.graph.report;
  ASSERT_NE(loop, nullptr);
  ASSERT_GE(loop->edge, 0) << loop->icp.message;
  for (std::size_t k = 1; k < 8; ++k)
    ASSERT_GE(a.pairs[k - 1].edge, 0) << a.pairs[k - 1].icp.message;

  // The chain: each view at the one before times its consecutive pair's measurement.
  std::vector<Pose> chain = {truth[0]};
  for (std::size_t k = 1; k < 8; ++k)
    chain.push_back(chain.back() * *a.pairs[k - 1].icp.source_to_target);
  Miss graph_worst{0, 0}, chain_worst{0, 0};
  for (std::size_t k = 1; k < 8; ++k) {
    const Miss g = errorAt(patches[k].pose(), truth[k], centroids[k]);
    const Miss c = errorAt(chain[k], truth[k], centroids[k]);
    std::printf("view %zu: graph %.2e deg %.2e mm, chain %.2e deg %.2e mm (at its centroid)\n", k,
                g.degrees, g.mm, c.degrees, c.mm);
    graph_worst = {std::max(graph_worst.degrees, g.degrees), std::max(graph_worst.mm, g.mm)};
    chain_worst = {std::max(chain_worst.degrees, c.degrees), std::max(chain_worst.mm, c.mm)};
  }
  std::printf(
      "worst: graph %.2e deg %.2e mm, chain %.2e deg %.2e mm; %zu pairs, %d solves, %d "
      "iterations\n",
      graph_worst.degrees, graph_worst.mm, chain_worst.degrees, chain_worst.mm, a.pairs.size(),
      a.graph.stages, a.graph.iterations);
  const PoseGraphEdgeReport& closure = a.graph.edges[std::size_t(loop->edge)];
  // The seams: the chain, the graph's start, leaves every consecutive pair exact and the whole
  // misclosure at the loop's seam; the graph spreads it, so its worst edge is below that.
  Miss seam_worst{0, 0};
  for (const PoseGraphEdgeReport& e : a.graph.edges)
    seam_worst = {std::max(seam_worst.degrees, e.after.degrees),
                  std::max(seam_worst.mm, e.after.mm)};
  std::printf("worst edge residual: chain %.2e deg %.2e mm, graph %.2e deg %.2e mm\n",
              closure.before.degrees, closure.before.mm, seam_worst.degrees, seam_worst.mm);
  EXPECT_LT(seam_worst.degrees, closure.before.degrees);
  EXPECT_LT(seam_worst.mm, closure.before.mm);

  std::printf(
      "loop closure: before %.2e deg %.2e mm, after %.2e deg %.2e mm, %.2f sigmas (expected "
      "%.2f)\n",
      closure.before.degrees, closure.before.mm, closure.after.degrees, closure.after.mm,
      closure.after.whitened, closure.expected);
  for (const PoseGraphEdgeReport& e : a.graph.edges)
    std::printf(
        "  edge view %d to %d: after %.2e deg %.2e mm, %.2f sigmas (expected %.2f), weight %.2f\n",
        e.source, e.target, e.after.degrees, e.after.mm, e.after.whitened, e.expected, e.weight);
  // |whitened r|^2 is a chi-square of about expected^2 = m degrees of freedom: below m + 4 sqrt(2
  // m) (its mean plus 4 standard deviations); ICP's covariance was measured up to 2x short of its
  // errors (test_icp's noise floor), so twice that root.
  const double m = closure.expected * closure.expected;
  EXPECT_LT(closure.after.whitened, 2 * std::sqrt(m + 4 * std::sqrt(2 * m)));
}

TEST(ViewAlignment, AnyThreadCountGivesTheSamePosesAndFailuresAreReported) {
  std::vector<Pose> truth;
  const std::vector<DepthPatch> views = noisyViews(3, truth);
  ViewAlignmentOptions options;
  options.icp.finest_level = 2;  // every 4th pixel: the thread rule does not depend on the level
  // No loop, but views 2 and 0 (0.49 of view 2's points land on view 0 at the guesses) as an
  // overlapping pair.
  options.loop = false;
  options.min_guessed_overlap = 0.4;
  std::vector<Pose> reference;
  for (int threads : {1, 2, 3, 0}) {
    std::vector<DepthPatch> patches = views;
    options.icp.threads = threads;
    const ViewAlignment a = alignViews(patches, options);
    ASSERT_TRUE(a.graph.converged) << a.graph.report;
    ASSERT_EQ(a.pairs.size(), 3u);
    EXPECT_STREQ(a.pairs[2].why, "overlap");
    EXPECT_GE(a.pairs[2].guessed_overlap, 0.4);
    std::size_t converged = 0;
    for (const AlignedPair& p : a.pairs) {
      // A pair is an edge exactly when ICP converged; a failed one says why.
      EXPECT_EQ(p.edge >= 0, p.icp.converged());
      EXPECT_EQ(p.icp.message.empty(), p.icp.converged());
      converged += p.icp.converged();
      if (threads == 1)
        std::printf("  %s view %d to %d: guessed overlap %.2f, %s\n", p.why, p.source_view,
                    p.target_view, p.guessed_overlap,
                    p.icp.converged() ? "converged" : p.icp.message.c_str());
    }
    EXPECT_EQ(a.graph.edges.size(), converged);
    for (std::size_t k = 0; k < patches.size(); ++k) {
      if (threads == 1) {
        reference.push_back(patches[k].pose());
        continue;
      }
      EXPECT_EQ(patches[k].pose().rotation, reference[k].rotation) << threads << " threads";
      EXPECT_EQ(patches[k].pose().translation, reference[k].translation) << threads << " threads";
    }
  }
  // View 2's guess 300 mm aside: its pair with view 1 fails, none other is chosen (nothing of it
  // lands on view 0), and it is cut off.
  std::vector<DepthPatch> patches = views;
  patches[2].setPose(Pose::fromAxisAngle({0, 0, 0}, {300, 0, 0}) * patches[2].pose());
  options.icp.threads = 2;
  try {
    alignViews(patches, options);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("view 2 is joined to the fixed view 0 by no chain of edges"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("view 2 to 1: too few correspondences"), std::string::npos) << what;
  }
  EXPECT_EQ(patches[2].pose().translation,
            (Pose::fromAxisAngle({0, 0, 0}, {300, 0, 0}) * views[2].pose()).translation);
}

}  // namespace
}  // namespace gridscan
