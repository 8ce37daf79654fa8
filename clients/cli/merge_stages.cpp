#include "clients/cli/merge_stages.h"

#include <sys/resource.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

#include "clients/cli/decode_summary.h"
#include "clients/cli/progress_line.h"
#include "pipeline/io/merged_ply.h"
#include "pipeline/merge/merged_mesh.h"

namespace gridscan::cli {
namespace {

// run() with `options` on `threads` and a progress line for `stage` while it runs.
template <typename Options, typename Run>
auto withProgress(const char* stage, int threads, Options& options, const Run& run) {
  ProgressLine progress(stage);
  options.threads = threads;
  options.progress = std::ref(progress);
  auto result = run();
  options.progress = nullptr;
  return result;
}

}  // namespace

void reportMissingViews(const std::vector<DepthPatch>& patches) {
  if (patches.empty()) return;
  std::string missing;
  std::uint32_t expected = patches.front().metadata().view;
  for (const DepthPatch& p : patches) {
    for (; expected < p.metadata().view; ++expected)
      missing += (missing.empty() ? "" : ", ") + std::to_string(expected);
    expected = p.metadata().view + 1;
  }
  if (missing.empty()) return;
  const bool one = missing.find(',') == std::string::npos;
  std::printf("  missing      %s %s: merged without %s\n", one ? "view" : "views", missing.c_str(),
              one ? "it" : "them");
}

void mergeAndWrite(std::vector<DepthPatch>& patches, const MergeStageOptions& o,
                   std::chrono::steady_clock::time_point start) {
  auto stage = std::chrono::steady_clock::now();
  OverlapOptions overlap;
  overlap.max_distance = o.max_distance;
  const OverlapReport report = withProgress("overlaps", o.threads, overlap,
                                            [&] { return removeOverlaps(patches, overlap); });
  std::size_t masked = 0, averaged = 0;
  for (const OverlapPatchCounts& c : report.patches) masked += c.masked, averaged += c.averaged;
  std::printf(
      "  overlaps     %.2f million points masked, %.2f million averaged, %zu overlapping "
      "pairs, %.1f s\n",
      millions(masked), millions(averaged), report.overlapping_pairs, secondsSince(stage));

  stage = std::chrono::steady_clock::now();
  MergeOptions merge;
  merge.max_distance = o.max_distance;
  const MergedMesh mesh =
      withProgress("merge", o.threads, merge, [&] { return mergePatches(patches, merge); });
  std::printf(
      "  merge        %.2f million vertices, %.2f million triangles (%zu across seams; %zu grid "
      "triangles dropped), %.1f s\n",
      millions(mesh.vertices), millions(mesh.triangles), mesh.seams.size(), mesh.dropped,
      secondsSince(stage));

  stage = std::chrono::steady_clock::now();
  writeMergedPly(o.out, patches, mesh);
  std::printf("  wrote        %s, %.1f MB, %.1f s\n", o.out.c_str(),
              double(std::filesystem::file_size(o.out)) / 1e6, secondsSince(stage));
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  std::printf("  total        %.1f s, peak memory %.0f MB\n", secondsSince(start),
              double(usage.ru_maxrss) / 1024);
}

}  // namespace gridscan::cli
