// The alignment of `gridscan process`: each view, as it comes, aligned by ICP onto the one before
// it (already aligned), from their relative pose guess; at the end the last view is also aligned
// to the first, to report how far the chain closes. The one place both patch sources (a folder,
// the live stream) align, so that a global alignment can replace the chain here alone.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/registration/icp.h"

namespace gridscan::cli {

class ViewChain {
 public:
  // `align` false keeps every patch at its own pose (the stage's guess).
  ViewChain(bool align, int threads);

  // Appends `patch` after the views already in the chain and aligns it onto the last of them, a
  // line a pair; a pair that fails keeps its guess, and its line says why.
  void add(DepthPatch patch);
  std::size_t size() const { return patches_.size(); }

  // The loop's closing error and the stage's summary line; then the patches, in the order added,
  // at their aligned poses.
  std::vector<DepthPatch> finish();

 private:
  bool align_;
  IcpOptions options_;
  std::vector<DepthPatch> patches_;
  std::vector<Pose> guesses_;  // each patch's pose as it came
  // Only the first view's pyramid (for the loop) and the last one's (for the next pair) are kept.
  std::optional<IcpPyramid> first_, last_;
  std::size_t converged_ = 0;
  double seconds_ = 0;  // spent aligning, not waiting for views
};

}  // namespace gridscan::cli
