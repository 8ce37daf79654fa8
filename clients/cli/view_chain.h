// The alignment of `gridscan process`: each view, as it comes, aligned by ICP onto the one before
// it (already aligned), from their relative pose guess; at the end the last view is also aligned
// to the first, and the pairs are solved together in a pose graph (view_alignment.h), which
// spreads the loop's closing error over them. The one place both patch sources (a folder, the
// live stream) align.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/registration/icp.h"
#include "pipeline/registration/view_alignment.h"

namespace gridscan::cli {

class ViewChain {
 public:
  // `align` false keeps every patch at its own pose (the stage's guess).
  ViewChain(bool align, int threads);

  // Appends `patch` after the views already in the chain and aligns it onto the last of them, a
  // line a pair; a pair that fails keeps its guess, and its line says why.
  void add(DepthPatch patch);
  std::size_t size() const { return patches_.size(); }

  // The loop's closing error, the pose graph's solve with each pair's residual, and the stage's
  // summary line; then the patches, in the order added, at their aligned poses (the chain's, when
  // the graph cannot place every view).
  std::vector<DepthPatch> finish();

 private:
  AlignedPair pairOf(std::size_t k, std::size_t t, const char* why, const IcpPyramid& source,
                     IcpResult icp) const;
  // The graph over pairs_, the poses written into patches_, a line a pair.
  void solveGraph();

  bool align_;
  ViewAlignmentOptions options_;
  std::vector<AlignedPair> pairs_;  // each view onto the one before, as aligned
  std::vector<DepthPatch> patches_;
  std::vector<Pose> guesses_;  // each patch's pose as it came
  // Only the first view's pyramid (for the loop) and the last one's (for the next pair) are kept.
  std::optional<IcpPyramid> first_, last_;
  double seconds_ = 0;  // spent aligning, not waiting for views
};

}  // namespace gridscan::cli
