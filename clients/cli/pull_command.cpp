// `gridscan pull ID | --scan ID --format gsp|ply|pcd|png [--frames]`: stored patches from
// gridscand into files <out>/patch-<id>.<format>: .gsp as the daemon stores them, .ply the grid
// triangulation's mesh, .pcd the organized cloud, .png the 16-bit depth (with its .camera.json).
// --frames also writes each recorded patch's frame set, <out>/patch-<id>.frames, the directory
// `gridscan decode` reads.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/cli/daemon_endpoint.h"
#include "clients/cli/patch_export.h"
#include "clients/client/client.h"
#include "pipeline/io/frame_set_file.h"

namespace gridscan::cli {
namespace {

void pull(const DaemonOptions& options, std::optional<std::uint64_t> id,
          std::optional<std::uint64_t> scan, const std::string& format, bool frames,
          const std::filesystem::path& out) {
  if (id.has_value() == scan.has_value())
    throw Error("pull: name one patch id, or --scan with a scan id");
  client::Client daemon = connectTo(options);
  std::vector<std::uint64_t> ids;
  if (id) ids.push_back(*id);
  if (scan) {
    for (const nlohmann::json& p : daemon.list(*scan)) {
      // Checked before anything is written, so that a scan not recorded writes nothing.
      if (frames && !p["frame_set"].get<bool>())
        throw Error("pull: patch " + std::to_string(p["id"].get<std::uint64_t>()) + " of scan " +
                    std::to_string(*scan) +
                    " has no frame set (its scan did not record: gridscan scan --record)");
      ids.push_back(p["id"]);
    }
    if (ids.empty()) throw Error("pull: scan " + std::to_string(*scan) + " has no stored patches");
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw Error(out.string() + ": cannot create the output directory: " + ec.message());
  for (const std::uint64_t i : ids) {
    // The frame set first: a patch without one then fails before its patch file is written.
    std::optional<FrameSet> frame_set;
    if (frames) frame_set = daemon.getFrames(i);
    const DepthPatch patch = daemon.get(i);
    const std::filesystem::path path = out / ("patch-" + std::to_string(i) + "." + format);
    writePatchAs(path, patch, format);
    std::printf("patch %llu (scan %llu, view %u): %zu points -> %s\n",
                static_cast<unsigned long long>(i),
                static_cast<unsigned long long>(patch.metadata().scan_id), patch.metadata().view,
                patch.validCount(), path.c_str());
    if (frame_set) {
      const std::filesystem::path dir = out / ("patch-" + std::to_string(i) + ".frames");
      writeFrameSet(dir, *frame_set);
      std::printf("patch %llu: frame set of %zu frames -> %s\n", static_cast<unsigned long long>(i),
                  frame_set->frames.size(), dir.c_str());
    }
  }
}

}  // namespace

void addPullCommand(CLI::App& app) {
  auto* command = app.add_subcommand("pull", "Fetch stored patches from gridscand into files");
  static DaemonOptions daemon_options;
  static std::optional<std::uint64_t> id, scan;
  static std::string format = "gsp";
  static std::filesystem::path out = "out";
  static bool frames = false;
  addEndpointOptions(command, daemon_options);
  command->add_option("id", id, "A patch id");
  command->add_option("--scan", scan, "Every stored patch of this scan");
  command
      ->add_option("--format", format,
                   "gsp (as stored), ply (the grid mesh), pcd (organized cloud) or png (16-bit "
                   "depth and its .camera.json)")
      ->check(CLI::IsMember(patchFormats()))
      ->capture_default_str();
  command->add_option("--out", out, "Output directory")->capture_default_str();
  command->add_flag("--frames", frames,
                    "Also write each patch's recorded frame set (patch-<id>.frames, for gridscan "
                    "decode)");
  command->callback([] { pull(daemon_options, id, scan, format, frames, out); });
}

}  // namespace gridscan::cli
