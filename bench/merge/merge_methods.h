// The merge methods that bench suite `merge` compares, each run in a process of its own (the
// bench binary started again with a hidden flag), so that each peak resident size is its own:
// ours (removeOverlaps, mergePatches and writeMergedPly, the path `gridscan process` runs after
// alignment), Open3D's ScalableTSDFVolume at two voxel sizes and Open3D's screened Poisson at two
// octree depths, all on the views of merge_views.h.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace gridscan::bench {

struct MergeMethod {
  std::string name;  // as the hidden flag takes it, e.g. "tsdf-0.1"
  std::string peer;  // what the report calls it; empty for ours
};

// Ours first.
const std::vector<MergeMethod>& mergeMethods();

// In the method's process: runs `name` on the views in `dir` and writes its results to `out`,
// one "key value" line each (ms, input_rss_kb, peak_rss_kb, triangles, the accuracy of
// mesh_accuracy.h in um, notes). Throws std::invalid_argument for an unknown name.
void runMergeMethod(const std::string& name, const std::filesystem::path& dir,
                    const std::filesystem::path& out);

// The results `runMergeMethod` wrote, by key.
std::map<std::string, std::string> readMethodResults(const std::filesystem::path& out);

}  // namespace gridscan::bench
