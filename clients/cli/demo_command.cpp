// `gridscan demo`: one measurement on the simulated rig, through the path a real scan takes. The
// projector's gamma is measured from flat frames; the `part` scene's view 0 is then scanned by the
// simulated projector and camera on a virtual rig with a heterodyne sequence that pre-compensates
// it (the acquisition library: frames paired with patterns, a FrameSet, a patch decoded with the
// rig's true model); the patch is triangulated on its grid, and out/part.gsp and out/part.ply are
// written. It prints the acquisition ratio, the depth error against the simulator's truth and the
// time of each stage.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/cli/decode_summary.h"
#include "clients/cli/depth_error.h"
#include "daemon/acquisition/view_scanner.h"
#include "drivers/factory.h"
#include "pipeline/core/error.h"
#include "pipeline/decode/fringe_decoder.h"
#include "pipeline/decode/projector_gamma.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/ply_export.h"
#include "sim/rig_spec.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "sim/virtual_rig/virtual_rig.h"

namespace gridscan::cli {
namespace {

constexpr int kView = 0;
// The flat frames' noise seeds; the camera seeds each frame with its frame id, from 1.
constexpr std::uint64_t kFlatNoiseSeed = 1001;

void runDemo(const std::filesystem::path& out_dir) {
  // The default rig: 1280x1024 8-bit camera, 912x1140 projector, gamma 2.2.
  const sim::RigSpec rig;
  auto start = std::chrono::steady_clock::now();
  sim::VirtualRig virtual_rig(rig, sim::namedScene("part"));
  const sim::ViewRenderer& renderer = virtual_rig.imager().viewRenderer(kView);
  const double t_cast = secondsSince(start);

  // The projector's gamma, measured as a scanner would: flat frames at 9 drive levels. The
  // projector drivers cannot show a flat level, so the simulator renders them.
  start = std::chrono::steady_clock::now();
  std::vector<double> drives;
  std::vector<FrameImage> flats;
  for (int k = 0; k <= 8; ++k) {
    drives.push_back(k / 8.0);
    flats.push_back(renderer.renderFlat(k / 8.0, kFlatNoiseSeed + std::uint64_t(k)));
  }
  const ProjectorResponse response = measureProjectorResponse(drives, flats, rig.camera.bit_depth);
  const double t_gamma = secondsSince(start);

  PatternSpec spec;  // het, 4 steps, periods 20,22,24, vertical fringes, 8-bit
  spec.width = rig.projector.intrinsics.width;
  spec.height = rig.projector.intrinsics.height;
  spec.gamma = response.gamma;  // pre-compensated with the measured gamma
  const PatternSequence sequence(spec);

  // The devices as a config names them.
  start = std::chrono::steady_clock::now();
  const drivers::DeviceContext context{&virtual_rig};
  const auto projector = drivers::makeProjector("sim", context);
  const auto camera = drivers::makeCamera("sim", context);
  acquisition::ScanOptions options;
  options.decode.threads = 0;
  acquisition::ViewScanner scanner(*projector, *camera, rig.model(), sequence, options);
  const double t_setup = secondsSince(start);

  start = std::chrono::steady_clock::now();
  PatchMetadata metadata;
  metadata.view = kView;
  const FrameSet frames = scanner.capture(metadata);
  const double t_capture = secondsSince(start);

  start = std::chrono::steady_clock::now();
  DecodeCounts counts;
  DepthPatch patch = scanner.decoder().decode(frames, counts);
  patch.setPose(renderer.cameraToWorld());
  const double t_decode = secondsSince(start);

  start = std::chrono::steady_clock::now();
  const CellMesh mesh = triangulate(patch);
  const double t_mesh = secondsSince(start);

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw Error(out_dir.string() + ": cannot create the output directory: " + ec.message());
  const auto gsp = out_dir / "part.gsp";
  const auto ply = out_dir / "part.ply";
  start = std::chrono::steady_clock::now();
  writePatchFile(gsp, patch);
  writePlyMesh(ply, patch, mesh);
  const double t_write = secondsSince(start);

  const sim::ViewTruth& truth = renderer.truth();
  const DepthError error = depthError(patch.depth(), truth.depth.depth());
  const std::size_t pixels = patch.depth().size();
  const std::size_t truth_valid = truth.depth.validCount();

  std::printf("gridscan demo: the part scene, view %d, measured on the simulated rig\n", kView);
  std::printf("  patterns     %s, %d frames\n", sequence.text().c_str(), sequence.count());
  std::printf("  devices      projector %s, camera %s, on a virtual rig\n", projector->id().c_str(),
              camera->id().c_str());
  std::printf(
      "  gamma        %.3f measured from 9 flat frames over %zu pixels (the simulator's is %.2f); "
      "the patterns pre-compensate it\n",
      response.gamma, response.pixels, rig.projector.gamma);
  std::printf(
      "  decoded with the rig's true model (rig.model()), %d-bit camera, noise seeded by frame "
      "id\n",
      rig.camera.bit_depth);
  printDecodeSummary(scanner.decoder(), patch, counts);
  std::printf("  truth        %zu valid pixels (e = %.3f); decoded %.1f%% of them, missed %zu\n",
              truth_valid, double(truth_valid) / double(pixels),
              truth_valid ? 100.0 * double(error.both) / double(truth_valid) : 0.0,
              error.truth_only);
  std::printf(
      "  depth error  over %zu pixels valid in both: RMS %.1f um, 99th percentile %.1f um, max "
      "%.1f um\n",
      error.both, error.rms_um, error.p99_um, error.max_um);
  std::printf("               %zu pixels decoded where the truth has no valid surface\n",
              error.decoded_only);
  std::printf("  mesh         %zu triangles\n", triangleCount(mesh));
  std::printf("  wrote        %s (%ju bytes), %s (%ju bytes)\n", gsp.c_str(),
              std::uintmax_t(std::filesystem::file_size(gsp)), ply.c_str(),
              std::uintmax_t(std::filesystem::file_size(ply)));
  std::printf(
      "  time         ray cast %.0f ms, gamma %.0f ms, devices and decoder setup %.0f ms, capture "
      "%.0f ms, decode %.0f ms, triangulate %.0f ms, write %.0f ms\n",
      1e3 * t_cast, 1e3 * t_gamma, 1e3 * t_setup, 1e3 * t_capture, 1e3 * t_decode, 1e3 * t_mesh,
      1e3 * t_write);
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto* demo = app.add_subcommand(
      "demo", "Measure the simulated part: render, decode, triangulate, write .gsp and .ply");
  static std::filesystem::path out_dir = "out";
  demo->add_option("--out", out_dir, "Output directory")->capture_default_str();
  demo->callback([] { runDemo(out_dir); });
}

}  // namespace gridscan::cli
