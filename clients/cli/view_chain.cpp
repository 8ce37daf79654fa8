#include "clients/cli/view_chain.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>

#include "clients/cli/decode_summary.h"
#include "pipeline/core/error.h"

namespace gridscan::cli {
namespace {

// The rotation angle (degrees) and translation (mm) of a pose: how far a correction moves.
std::pair<double, double> sizeOf(const Pose& pose) {
  return {Eigen::AngleAxisd(pose.rotation).angle() * 180 / M_PI, pose.translation.norm()};
}

}  // namespace

ViewChain::ViewChain(bool align, int threads) : align_(align) {
  options_.icp.threads = threads;
  // A decoded patch's noise makes the finest level creep to its tolerances: its default 10 steps
  // left 2 of make demo's 7 pairs unconverged, 30 converge them all (37 and 43 steps in all).
  options_.icp.levels[0].iterations = 30;
}

// A pair of views k onto t as view_alignment.h records it.
AlignedPair ViewChain::pairOf(std::size_t k, std::size_t t, const char* why,
                              const IcpPyramid& source, IcpResult icp) const {
  AlignedPair pair;
  pair.source = k, pair.target = t;
  pair.source_view = int(patches_[k].metadata().view);
  pair.target_view = int(patches_[t].metadata().view);
  pair.why = why;
  pair.source_centroid = source.centroid.front();
  pair.icp = std::move(icp);
  return pair;
}

void ViewChain::add(DepthPatch patch) {
  guesses_.push_back(patch.pose());
  patches_.push_back(std::move(patch));
  if (!align_) return;
  const auto start = std::chrono::steady_clock::now();
  IcpPyramid pyramid = icpPyramid(patches_.back(), options_.icp);
  const std::size_t k = patches_.size() - 1;
  if (k == 0) {
    first_ = pyramid;
    last_ = std::move(pyramid);
    seconds_ += secondsSince(start);
    return;
  }
  const Pose guess = guesses_[k - 1].inverse() * guesses_[k];
  const IcpResult r = alignPair(pyramid, *last_, guess, options_.icp);
  pairs_.push_back(pairOf(k, k - 1, "consecutive", pyramid, r));
  last_ = std::move(pyramid);
  const std::string pair = "view " + std::to_string(patches_[k].metadata().view) + " to " +
                           std::to_string(patches_[k - 1].metadata().view);
  if (r.converged()) {
    patches_[k].setPose(patches_[k - 1].pose() * *r.source_to_target);
    const auto [degrees, mm] = sizeOf(guess.inverse() * *r.source_to_target);
    std::printf(
        "  align        %s: moved %.4f deg, %.4f mm from the guess; residual %.4f mm "
        "RMS, %.0f%% overlap, %d steps\n",
        pair.c_str(), degrees, mm, r.rms, 100 * r.overlap, r.iterations);
  } else {
    patches_[k].setPose(patches_[k - 1].pose() * guess);
    std::printf("  align        %s: %s; kept its guess\n", pair.c_str(), r.message.c_str());
  }
  std::fflush(stdout);
  seconds_ += secondsSince(start);
}

std::vector<DepthPatch> ViewChain::finish() {
  if (!align_) {
    std::printf("  align        skipped (--no-align): each patch stays at its own pose\n");
    return std::move(patches_);
  }
  const auto start = std::chrono::steady_clock::now();
  if (patches_.size() > 2) {
    const Pose chained = patches_.front().pose().inverse() * patches_.back().pose();
    const IcpResult r = alignPair(*last_, *first_, chained, options_.icp);
    if (r.converged()) {
      const auto [degrees, mm] = sizeOf(chained.inverse() * *r.source_to_target);
      std::printf(
          "  align        loop: the last view sits %.4f deg, %.4f mm from where the first "
          "puts it by the chain\n",
          degrees, mm);
    } else {
      std::printf("  align        loop: the last view to the first: %s\n", r.message.c_str());
    }
    pairs_.push_back(pairOf(patches_.size() - 1, 0, "loop", *last_, r));
  }
  if (patches_.size() > 1) solveGraph();
  first_.reset();
  last_.reset();
  seconds_ += secondsSince(start);
  const auto converged = std::count_if(pairs_.begin(), pairs_.end(), [](const AlignedPair& p) {
    return std::string_view(p.why) == "consecutive" && p.icp.converged();
  });
  std::printf("  align        %td of %zu consecutive pairs converged, %.1f s\n", converged,
              patches_.empty() ? 0 : patches_.size() - 1, seconds_);
  return std::move(patches_);
}

void ViewChain::solveGraph() {
  // On an error the patches keep their poses, the chain's (view_alignment.h).
  try {
    const ViewAlignment solved = solveAlignedPairs(patches_, pairs_, options_);
    double worst_degrees = 0, worst_mm = 0;
    for (const AlignedPair& pair : solved.pairs) {
      if (pair.edge < 0) continue;
      const PoseGraphEdgeReport& e = solved.graph.edges[std::size_t(pair.edge)];
      std::printf(
          "  align        graph: view %d to %d: residual %.4f deg, %.4f mm (%.1f sigma; %.1f "
          "expected) after, %.4f deg, %.4f mm before\n",
          pair.source_view, pair.target_view, e.after.degrees, e.after.mm, e.after.whitened,
          e.expected, e.before.degrees, e.before.mm);
      worst_degrees = std::max(worst_degrees, e.after.degrees);
      worst_mm = std::max(worst_mm, e.after.mm);
    }
    std::printf(
        "  align        graph: %zu views, %zu pairs, %s in %d iterations; the worst pair's "
        "residual %.4f deg, %.4f mm\n",
        patches_.size(), solved.graph.edges.size(),
        solved.graph.converged ? "converged" : "stopped", solved.graph.iterations, worst_degrees,
        worst_mm);
  } catch (const Error& e) {
    std::printf("  align        graph: %s; the views keep the chain's poses\n", e.what());
  }
}

}  // namespace gridscan::cli
