// `gridscan process DIR|FILES... -o merged.ply`, or `gridscan process --from ENDPOINT --scan
// ID|new -o merged.ply`: the processing pipeline (issue 18). The patches of one scan, from a
// folder of .gsp files (patch_folder.h) or live from gridscand as they are stored (live_scan.h),
// each aligned onto the one before as it comes (view_chain.h), then cleaned of their overlaps,
// merged and written as a streamed PLY (merge_stages.h), with a progress line per stage on a
// terminal and a summary at the end.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/cli/daemon_endpoint.h"
#include "clients/cli/live_scan.h"
#include "clients/cli/merge_stages.h"
#include "clients/cli/patch_folder.h"
#include "clients/cli/view_chain.h"
#include "pipeline/core/error.h"

namespace gridscan::cli {
namespace {

struct ProcessOptions {
  std::vector<std::filesystem::path> inputs;
  bool skip_bad = false;
  std::optional<std::string> from;  // a daemon's control endpoint: the live form
  std::string scan;                 // with --from: a scan id, or "new"
  std::optional<int> views;         // with --scan new
  DaemonOptions daemon;             // --timeout and the CURVE keys; --from is its endpoint
  MergeStageOptions merge;
  bool align = true;
};

// The live form's options, checked: --scan is an id or "new", --views goes with "new" only.
LiveScanOptions liveOptions(const ProcessOptions& o) {
  if (!o.inputs.empty())
    throw Error("process: --from takes the scan from the daemon; give no patch files with it");
  if (o.skip_bad) throw Error("process: --skip-bad is for patch files, not for --from");
  LiveScanOptions live;
  live.daemon = o.daemon;
  live.daemon.endpoint = *o.from;
  if (o.scan.empty()) throw Error("process: --from needs --scan ID (or --scan new)");
  if (o.scan == "new") {
    live.scan.views = o.views;
    return live;
  }
  if (o.views) throw Error("process: --views is for --scan new, not an existing scan");
  std::size_t end = 0;
  try {
    live.scan_id = std::stoull(o.scan, &end);
  } catch (const std::logic_error&) {
    end = 0;
  }
  if (end == 0 || end != o.scan.size() || o.scan.front() == '-')
    throw Error("process: --scan '" + o.scan + "' is neither a scan id nor new");
  return live;
}

void runProcess(const ProcessOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  ViewChain chain(o.align, o.merge.threads);
  if (o.from) {
    followScan(liveOptions(o), chain);
  } else {
    if (o.inputs.empty())
      throw Error("process: give a directory or .gsp files, or --from ENDPOINT --scan ID");
    if (!o.scan.empty() || o.views)
      throw Error("process: --scan and --views are for the live form, with --from");
    readFolder(o.inputs, o.skip_bad, chain);
  }
  std::vector<DepthPatch> patches = chain.finish();
  reportMissingViews(patches);
  mergeAndWrite(patches, o.merge, start);
}

}  // namespace

void addProcessCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "process",
      "Merge a scan's patches into one mesh, from .gsp files or live from gridscand: each view "
      "aligned, overlaps removed and averaged");
  static ProcessOptions o;
  cmd->add_option("inputs", o.inputs, "Directories of .gsp patches, or .gsp files");
  cmd->add_option("-o,--out", o.merge.out, "The merged mesh, binary PLY")->required();
  cmd->add_option("--threads", o.merge.threads, "Threads (0: one per core)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-distance", o.merge.max_distance,
                  "How far apart (mm, along the normal) two patches' points may be and still be "
                  "one spot")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("!--no-align", o.align,
                "Keep each patch at its own pose (the stage's guess) instead of aligning by ICP");
  cmd->add_flag("--skip-bad", o.skip_bad,
                "Skip a patch that does not read, saying so, instead of stopping");
  cmd->add_option("--from", o.from,
                  "Live: gridscand's control endpoint, e.g. tcp://127.0.0.1:5560; the scan's "
                  "patches are taken as they are stored");
  cmd->add_option("--scan", o.scan,
                  "Live: the scan to process, a scan id (running or stored), or new to start one");
  cmd->add_option("--views", o.views, "Live, with --scan new: the scan's views")
      ->check(CLI::Range(1, 360));
  addConnectionOptions(cmd, o.daemon);
  cmd->callback([] { runProcess(o); });
}

}  // namespace gridscan::cli
