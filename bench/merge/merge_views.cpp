#include "bench/merge/merge_views.h"

#include <string>

#include "pipeline/io/gsp_file.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "tests/pipeline/icp_pair.h"

namespace gridscan::bench {
namespace {

std::filesystem::path viewFile(const std::filesystem::path& dir, bool truth, int view) {
  return dir / ((truth ? "truth-" : "view-") + std::to_string(view) + ".gsp");
}

}  // namespace

void writeMergeViews(const std::filesystem::path& dir) {
  sim::RigSpec rig;
  rig.camera.intrinsics.distortion = {};
  const sim::Scene part = sim::namedScene("part");
  for (int view = 0; view < kMergeViews; ++view) {
    const sim::ViewRenderer renderer(rig, part, view);
    DepthPatch truth = renderer.truth().depth;
    truth.metadata().view = std::uint32_t(view);
    writePatchFile(viewFile(dir, true, view), truth);
    // Depth noise moves the point along its ray: the decoder's error is one of phase, hence of
    // the ray's crossing with the projector's plane.
    writePatchFile(viewFile(dir, false, view), noisy(truth, kMergeSigma, 100 + view));
  }
}

std::vector<DepthPatch> readMergeViews(const std::filesystem::path& dir, bool truth) {
  std::vector<DepthPatch> views;
  for (int view = 0; view < kMergeViews; ++view)
    views.push_back(readPatchFile(viewFile(dir, truth, view)));
  return views;
}

std::vector<float> truthSamples(const std::filesystem::path& dir) {
  std::vector<float> xyz;
  for (const DepthPatch& patch : readMergeViews(dir, true))
    for (int v = 0; v < patch.height(); v += 2)
      for (int u = 0; u < patch.width(); u += 2)
        if (patch.valid(u, v)) {
          const Eigen::Vector3d p = patch.worldPoint(u, v);
          xyz.insert(xyz.end(), {float(p.x()), float(p.y()), float(p.z())});
        }
  return xyz;
}

}  // namespace gridscan::bench
