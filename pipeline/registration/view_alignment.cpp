#include "pipeline/registration/view_alignment.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <utility>

#include "pipeline/core/error.h"
#include "pipeline/geometry/projection.h"

namespace gridscan {
namespace {

// The fraction of the source's valid points, on the pyramids' coarsest level, that, moved by
// `s2t`, land on a target pixel whose depth is within `distance` of theirs.
double guessedOverlap(const IcpPyramid& source_pyramid, const IcpPyramid& target_pyramid,
                      const Pose& s2t, double distance) {
  const DepthPatch& source = source_pyramid.levels.back();
  const DepthPatch& target = target_pyramid.levels.back();
  const int w = source.width();
  const std::size_t row = static_cast<std::size_t>(w);
  const ProjectionLens lens(target.camera());
  const Eigen::Matrix3f rot = s2t.rotation.cast<float>();
  const Eigen::Vector3f tr = s2t.translation.cast<float>();
  std::vector<float> x(row), y(row), z(row);
  std::vector<std::int32_t> cu(row), cv(row);
  std::size_t valid = 0, landed = 0;
  for (int v = 0; v < source.height(); ++v) {
    projectRow(source.depth().row(v), source.camera().rayX().row(v), source.camera().rayY().row(v),
               w, rot, tr, lens, target.width(), target.height(), x.data(), y.data(), z.data(),
               cu.data(), cv.data());
    for (int u = 0; u < w; ++u) {
      if (!source.valid(u, v)) continue;
      ++valid;
      const std::size_t i = std::size_t(u);
      if (cu[i] < 0 || cv[i] < 0 || cu[i] >= target.width() || cv[i] >= target.height()) continue;
      // A NaN target depth fails the comparison.
      if (std::abs(double(z[i]) - double(target.depth()(cu[i], cv[i]))) <= distance) ++landed;
    }
  }
  return valid ? double(landed) / double(valid) : 0;
}

void validate(const std::vector<DepthPatch>& patches, const ViewAlignmentOptions& o) {
  auto fail = [](const std::string& what) { throw Error("view alignment: " + what); };
  if (patches.size() < 2) fail("needs at least 2 views, not " + std::to_string(patches.size()));
  if (!(o.min_guessed_overlap >= 0)) fail("min_guessed_overlap must not be negative");
  if (!(o.guessed_overlap_distance > 0)) fail("guessed_overlap_distance must be positive");
  if (!(o.min_residual_sigma > 0) || !std::isfinite(o.min_residual_sigma))
    fail("min_residual_sigma must be positive and finite");
  std::set<std::uint32_t> views;
  for (const DepthPatch& p : patches)
    if (!views.insert(p.metadata().view).second)
      fail("view " + std::to_string(p.metadata().view) + " is given twice");
}

// The pairs to align, consecutive first (they make the start's chain), then the loop, then the
// overlapping others.
std::vector<AlignedPair> choosePairs(const std::vector<DepthPatch>& patches,
                                     const std::vector<IcpPyramid>& pyramids,
                                     const ViewAlignmentOptions& o) {
  const std::size_t n = patches.size();
  auto pair = [&](std::size_t s, std::size_t t, const char* why) {
    AlignedPair p;
    p.source = s, p.target = t;
    p.source_view = int(patches[s].metadata().view),
    p.target_view = int(patches[t].metadata().view);
    p.why = why;
    const Pose s2t = patches[t].pose().inverse() * patches[s].pose();
    p.guessed_overlap = guessedOverlap(pyramids[s], pyramids[t], s2t, o.guessed_overlap_distance);
    return p;
  };
  std::vector<AlignedPair> pairs;
  for (std::size_t k = 1; k < n; ++k) pairs.push_back(pair(k, k - 1, "consecutive"));
  const bool loop = o.loop && n > 2;
  if (loop) pairs.push_back(pair(n - 1, 0, "loop"));

  for (std::size_t s = 2; s < n; ++s)
    for (std::size_t t = 0; t + 1 < s; ++t) {
      if (loop && s == n - 1 && t == 0) continue;
      AlignedPair p = pair(s, t, "overlap");
      if (p.guessed_overlap >= o.min_guessed_overlap) pairs.push_back(std::move(p));
    }
  return pairs;
}

}  // namespace

ViewAlignment alignViews(std::vector<DepthPatch>& patches, const ViewAlignmentOptions& options) {
  validate(patches, options);
  std::vector<IcpPyramid> pyramids;
  for (const DepthPatch& p : patches) pyramids.push_back(icpPyramid(p, options.icp));
  ViewAlignment out;
  out.pairs = choosePairs(patches, pyramids, options);

  for (std::size_t k = 0; k < out.pairs.size(); ++k) {
    AlignedPair& p = out.pairs[k];
    const Pose guess = patches[p.target].pose().inverse() * patches[p.source].pose();
    p.icp = alignPair(pyramids[p.source], pyramids[p.target], guess, options.icp);
    p.source_centroid = pyramids[p.source].centroid.front();
    if (options.progress) options.progress(k + 1, out.pairs.size());
  }
  return solveAlignedPairs(patches, std::move(out.pairs), options);
}

ViewAlignment solveAlignedPairs(std::vector<DepthPatch>& patches, std::vector<AlignedPair> pairs,
                                const ViewAlignmentOptions& options) {
  validate(patches, options);
  ViewAlignment out;
  out.pairs = std::move(pairs);
  std::vector<PoseGraphEdge> edges;
  for (AlignedPair& p : out.pairs) {
    p.edge = -1;
    if (!p.icp.converged()) continue;
    p.edge = int(edges.size());
    const double sigma = std::max(p.icp.rms, options.min_residual_sigma);
    edges.push_back({p.source_view, p.target_view, *p.icp.source_to_target,
                     p.icp.information / (sigma * sigma),
                     *p.icp.source_to_target * p.source_centroid});
  }
  // The start: the fixed view at its guess, the others reached through the converged pairs in
  // their order, so along the consecutive chain where it holds.
  std::vector<PoseGraphNode> nodes;
  std::size_t fixed = 0;
  for (std::size_t k = 0; k < patches.size(); ++k) {
    nodes.push_back({int(patches[k].metadata().view), patches[k].pose()});
    if (options.graph.fixed_view && nodes.back().view == *options.graph.fixed_view) fixed = k;
  }
  std::vector<bool> placed(patches.size(), false);
  placed[fixed] = true;
  for (bool grew = true; grew;) {
    grew = false;
    for (const AlignedPair& p : out.pairs) {
      if (p.edge < 0 || placed[p.source] == placed[p.target]) continue;
      const Pose& s2t = *p.icp.source_to_target;
      if (placed[p.target])
        nodes[p.source].camera_to_world = nodes[p.target].camera_to_world * s2t;
      else
        nodes[p.target].camera_to_world = nodes[p.source].camera_to_world * s2t.inverse();
      placed[p.source] = placed[p.target] = grew = true;
    }
  }

  try {
    out.graph = solvePoseGraph(nodes, edges, options.graph);
  } catch (const Error& e) {
    std::string failed;
    for (const AlignedPair& p : out.pairs)
      if (p.edge < 0)
        failed += "; view " + std::to_string(p.source_view) + " to " +
                  std::to_string(p.target_view) + ": " + p.icp.message;
    throw Error("view alignment: " + std::string(e.what()) + failed);
  }
  for (std::size_t k = 0; k < patches.size(); ++k) patches[k].setPose(out.graph.camera_to_world[k]);
  return out;
}

}  // namespace gridscan
