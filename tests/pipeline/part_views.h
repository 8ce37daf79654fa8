// The simulator's `part` turntable (8 views, 45 degrees apart) as truth depth patches at their
// true poses: the set-up of the merge tests.
#pragma once

#include <vector>

#include "pipeline/core/depth_patch.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"

namespace gridscan::testing {

// The truth depth of the first `views` views (camera_to_world poses, no confidence).
inline std::vector<DepthPatch> partTruthViews(int views = 8) {
  const sim::RigSpec rig;
  const sim::Scene part = sim::namedScene("part");
  std::vector<DepthPatch> patches;
  for (int view = 0; view < views; ++view)
    patches.push_back(sim::ViewRenderer(rig, part, view).truth().depth);
  return patches;
}

}  // namespace gridscan::testing
