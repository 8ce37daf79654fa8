// `gridscan process DIR|FILES... -o merged.ply`: the processing pipeline offline (issue 18): the
// .gsp patches of one scan, aligned view to view by ICP from their pose guesses, cleaned of their
// overlaps (averaged where several
// measure a spot) and merged into one triangle mesh, written as a streamed PLY, with a progress
// line per stage on a terminal and a summary at the end.
#include <sys/resource.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/cli/decode_summary.h"
#include "clients/cli/progress_line.h"
#include "pipeline/core/error.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/merged_ply.h"
#include "pipeline/merge/merged_mesh.h"
#include "pipeline/merge/overlap_removal.h"
#include "pipeline/registration/icp.h"

namespace gridscan::cli {
namespace {

namespace fs = std::filesystem;

struct ProcessOptions {
  std::vector<fs::path> inputs;
  fs::path out;
  int threads = 0;
  bool skip_bad = false;
  float max_distance = OverlapOptions{}.max_distance;
  bool align = true;
};

// The .gsp files of the inputs: a directory's, sorted by name, and files as given.
std::vector<fs::path> patchFiles(const std::vector<fs::path>& inputs) {
  std::vector<fs::path> files;
  for (const fs::path& input : inputs) {
    if (!fs::is_directory(input)) {
      if (!fs::exists(input)) throw Error(input.string() + ": no such file or directory");
      files.push_back(input);
      continue;
    }
    std::vector<fs::path> found;
    for (const fs::directory_entry& entry : fs::directory_iterator(input))
      if (entry.is_regular_file() && entry.path().extension() == ".gsp")
        found.push_back(entry.path());
    if (found.empty()) throw Error(input.string() + ": no .gsp patches in it");
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

struct LoadedPatch {
  fs::path file;
  DepthPatch patch;
};

// Reads the patches, refusing (or with --skip-bad skipping, each reported) a file that does not
// read; then checks that they are one scan's views, each once, at poses that are not all the same.
std::vector<LoadedPatch> loadScan(const std::vector<fs::path>& files, bool skip_bad) {
  std::vector<LoadedPatch> loaded;
  ProgressLine progress("read");
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      loaded.push_back({files[i], readPatchFile(files[i])});
    } catch (const Error& e) {
      if (!skip_bad) throw;
      std::printf("  skipped      %s\n", e.what());
    }
    progress(i + 1, files.size());
  }
  if (loaded.empty()) throw Error("no patch could be read");
  std::sort(loaded.begin(), loaded.end(), [](const LoadedPatch& a, const LoadedPatch& b) {
    return a.patch.metadata().view < b.patch.metadata().view;
  });
  const LoadedPatch& first = loaded.front();
  for (std::size_t i = 1; i < loaded.size(); ++i) {
    const LoadedPatch& p = loaded[i];
    if (p.patch.metadata().scan_id != first.patch.metadata().scan_id)
      throw Error(p.file.string() + " is of scan " + std::to_string(p.patch.metadata().scan_id) +
                  ", " + first.file.string() + " of scan " +
                  std::to_string(first.patch.metadata().scan_id) +
                  ": process one scan's patches at a time");
    if (p.patch.metadata().view == loaded[i - 1].patch.metadata().view)
      throw Error(p.file.string() + " and " + loaded[i - 1].file.string() + " are both view " +
                  std::to_string(p.patch.metadata().view));
  }
  if (loaded.size() > 1) {
    bool all_same = true;
    for (const LoadedPatch& p : loaded)
      all_same = all_same && p.patch.pose().matrix() == first.patch.pose().matrix();
    if (all_same)
      throw Error("the " + std::to_string(loaded.size()) +
                  " patches all have the same pose: they carry no pose guesses (a scan with a "
                  "stage gives each view its own), so they cannot be placed");
  }
  return loaded;
}

// Views between the first and the last that are not there.
std::string missingViews(const std::vector<LoadedPatch>& loaded) {
  std::string missing;
  std::uint32_t expected = loaded.front().patch.metadata().view;
  for (const LoadedPatch& p : loaded) {
    for (; expected < p.patch.metadata().view; ++expected)
      missing += (missing.empty() ? "" : ", ") + std::to_string(expected);
    expected = p.patch.metadata().view + 1;
  }
  return missing;
}

double millions(std::size_t n) {
  return double(n) / 1e6;
}

// The rotation angle (degrees) and translation (mm) of a pose: how far a correction moves.
std::pair<double, double> sizeOf(const Pose& pose) {
  return {Eigen::AngleAxisd(pose.rotation).angle() * 180 / M_PI, pose.translation.norm()};
}

// Each view aligned to the one before it, already aligned, by ICP from their relative pose
// guess; a pair that fails keeps its guess, said on its line. The last view is also aligned to
// the first, to report how far the chain closes (a pose graph would spread that over the loop;
// it is not built yet). One line a pair.
void alignChain(std::vector<DepthPatch>& patches, int threads) {
  const auto start = std::chrono::steady_clock::now();
  IcpOptions options;
  options.threads = threads;
  // A decoded patch's noise makes the finest level creep to its tolerances: its default 10 steps
  // left 2 of make demo's 7 pairs unconverged, 30 converge them all (37 and 43 steps in all).
  options.levels[0].iterations = 30;
  std::vector<IcpPyramid> pyramids;
  {
    ProgressLine progress("pyramids");
    for (std::size_t k = 0; k < patches.size(); ++k) {
      pyramids.push_back(icpPyramid(patches[k], options));
      progress(k + 1, patches.size());
    }
  }
  std::vector<Pose> guesses;
  for (const DepthPatch& p : patches) guesses.push_back(p.pose());
  std::size_t converged = 0;
  ProgressLine progress("align");
  for (std::size_t k = 1; k < patches.size(); ++k) {
    const Pose guess = guesses[k - 1].inverse() * guesses[k];
    const IcpResult r = alignPair(pyramids[k], pyramids[k - 1], guess, options);
    const std::string pair = "view " + std::to_string(patches[k].metadata().view) + " to " +
                             std::to_string(patches[k - 1].metadata().view);
    if (r.converged()) {
      ++converged;
      patches[k].setPose(patches[k - 1].pose() * *r.source_to_target);
      const auto [degrees, mm] = sizeOf(guess.inverse() * *r.source_to_target);
      std::printf(
          "  align        %s: moved %.4f deg, %.4f mm from the guess; residual %.4f mm "
          "RMS, %.0f%% overlap, %d steps\n",
          pair.c_str(), degrees, mm, r.rms, 100 * r.overlap, r.iterations);
    } else {
      patches[k].setPose(patches[k - 1].pose() * guess);
      std::printf("  align        %s: %s; kept its guess\n", pair.c_str(), r.message.c_str());
    }
    progress(k, patches.size() - 1);
  }
  if (patches.size() > 2) {
    const std::size_t last = patches.size() - 1;
    const Pose chained = patches[0].pose().inverse() * patches[last].pose();
    const IcpResult r = alignPair(pyramids[last], pyramids[0], chained, options);
    if (r.converged()) {
      const auto [degrees, mm] = sizeOf(chained.inverse() * *r.source_to_target);
      std::printf(
          "  align        loop: the last view sits %.4f deg, %.4f mm from where the first "
          "puts it (not spread over the loop)\n",
          degrees, mm);
    } else {
      std::printf("  align        loop: the last view to the first: %s\n", r.message.c_str());
    }
  }
  std::printf("  align        %zu of %zu pairs converged, %.1f s\n", converged, patches.size() - 1,
              secondsSince(start));
}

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

void runProcess(const ProcessOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  auto stage = start;
  const std::vector<fs::path> files = patchFiles(o.inputs);
  std::vector<LoadedPatch> loaded = loadScan(files, o.skip_bad);
  std::vector<DepthPatch> patches;
  patches.reserve(loaded.size());
  std::size_t points = 0;
  for (LoadedPatch& p : loaded) {
    points += p.patch.validCount();
    patches.push_back(std::move(p.patch));
  }
  std::printf("gridscan process: %zu views of scan %llu (%.2f million points)\n", patches.size(),
              static_cast<unsigned long long>(patches.front().metadata().scan_id),
              millions(points));
  std::printf("  read         %zu patches in %.1f s\n", patches.size(), secondsSince(stage));
  if (const std::string missing = missingViews(loaded); !missing.empty())
    std::printf("  missing      %s %s: merged without %s\n",
                missing.find(',') == std::string::npos ? "view" : "views", missing.c_str(),
                missing.find(',') == std::string::npos ? "it" : "them");
  if (o.align)
    alignChain(patches, o.threads);
  else
    std::printf("  align        skipped (--no-align): each patch stays at its own pose\n");

  stage = std::chrono::steady_clock::now();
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
              double(fs::file_size(o.out)) / 1e6, secondsSince(stage));
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  std::printf("  total        %.1f s, peak memory %.0f MB\n", secondsSince(start),
              double(usage.ru_maxrss) / 1024);
}

}  // namespace

void addProcessCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "process", "Merge a scan's .gsp patches into one mesh: overlaps removed and averaged");
  static ProcessOptions o;
  cmd->add_option("inputs", o.inputs, "Directories of .gsp patches, or .gsp files")->required();
  cmd->add_option("-o,--out", o.out, "The merged mesh, binary PLY")->required();
  cmd->add_option("--threads", o.threads, "Threads (0: one per core)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-distance", o.max_distance,
                  "How far apart (mm, along the normal) two patches' points may be and still be "
                  "one spot")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("!--no-align", o.align,
                "Keep each patch at its own pose (the stage's guess) instead of aligning by ICP");
  cmd->add_flag("--skip-bad", o.skip_bad,
                "Skip a patch that does not read, saying so, instead of stopping");
  cmd->callback([] { runProcess(o); });
}

}  // namespace gridscan::cli
