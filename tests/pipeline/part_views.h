// The simulator's `part` turntable (8 views, 45 degrees apart) as truth depth patches at their
// true poses: the set-up of the merge tests.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"

namespace gridscan::testing {

// Pixels within `radius` of an edge of the surface: of a crease (4-neighbours whose true normals
// differ by more than 10 degrees), or of the surface's end (a neighbour without a point).
inline Grid<std::uint8_t> nearEdges(const sim::ViewTruth& truth, int radius) {
  const int w = truth.depth.width(), h = truth.depth.height();
  Grid<std::uint8_t> edge(w, h, 0), near(w, h, 0);
  const auto normal = [&](int u, int v) {
    const auto& n = truth.normal(u, v);
    return Eigen::Vector3f(n[0], n[1], n[2]);
  };
  const float cos_crease = std::cos(10.0f * 3.14159265f / 180);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (!truth.valid(u, v)) continue;
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int nu = u + du, nv = v + dv;
        if (nu < 0 || nv < 0 || nu >= w || nv >= h || !truth.valid(nu, nv) ||
            normal(u, v).dot(normal(nu, nv)) < cos_crease)
          edge(u, v) = 1;
      }
    }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      if (edge(u, v))
        for (int y = std::max(0, v - radius); y <= std::min(h - 1, v + radius); ++y)
          for (int x = std::max(0, u - radius); x <= std::min(w - 1, u + radius); ++x)
            near(x, y) = 1;
  return near;
}

// The default rig with its camera binned `factor` x `factor`: the same lens and field of view with
// fewer, larger pixels (pixel u' covers pixels factor u' to factor u' + factor - 1). The full
// turntable's merge tests take a quarter of the time at factor 2 (they run under ASan too).
inline sim::RigSpec binnedRig(int factor) {
  sim::RigSpec rig;
  CameraIntrinsics& c = rig.camera.intrinsics;
  const double f = factor;
  c.width /= factor, c.height /= factor;
  c.fx /= f, c.fy /= f;
  c.cx = (c.cx - (f - 1) / 2) / f, c.cy = (c.cy - (f - 1) / 2) / f;
  return rig;
}

// The truth depth of the first `views` views (camera_to_world poses, no confidence) on the rig
// binnedRig(binning), and when `near_edges` is given, each view's nearEdges(radius).
inline std::vector<DepthPatch> partTruthViews(int views = 8,
                                              std::vector<Grid<std::uint8_t>>* near_edges = nullptr,
                                              int radius = 0, int binning = 1) {
  const sim::RigSpec rig = binnedRig(binning);
  const sim::Scene part = sim::namedScene("part");
  std::vector<DepthPatch> patches;
  for (int view = 0; view < views; ++view) {
    const sim::ViewRenderer renderer(rig, part, view);
    patches.push_back(renderer.truth().depth);
    if (near_edges) near_edges->push_back(nearEdges(renderer.truth(), radius));
  }
  return patches;
}

}  // namespace gridscan::testing
