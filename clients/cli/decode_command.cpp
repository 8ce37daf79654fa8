// `gridscan decode FRAMES_DIR --calib rig.json -o patch.gsp`: a recorded frame set
// (pipeline/io/frame_set_file.h) decoded offline with a rig calibration into a .gsp patch, with a
// summary of what was measured and why the other pixels were rejected.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

#include "clients/cli/commands.h"
#include "clients/cli/decode_summary.h"
#include "pipeline/core/error.h"
#include "pipeline/decode/fringe_decoder.h"
#include "pipeline/geometry/triangulate.h"
#include "pipeline/io/calibration_file.h"
#include "pipeline/io/frame_set_file.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/ply_export.h"

namespace gridscan::cli {
namespace {

struct DecodeCommandOptions {
  std::filesystem::path frames;
  std::filesystem::path calib;
  std::filesystem::path out;
  std::filesystem::path ply;  // empty: no mesh
  DecodeOptions decode;
  bool u16 = false;
};

void runDecode(const DecodeCommandOptions& o) {
  // The calibration first: it is small, so a wrong path fails before the frames are read.
  auto start = std::chrono::steady_clock::now();
  const RigModel rig = loadRig(o.calib);
  const double t_calib = secondsSince(start);

  start = std::chrono::steady_clock::now();
  const FrameSet frames = readFrameSet(o.frames);
  const double t_read = secondsSince(start);

  start = std::chrono::steady_clock::now();
  // A mismatch between frames and rig shows in either step; its message names both files.
  auto naming = [&](auto&& step) {
    try {
      return step();
    } catch (const Error& e) {
      throw Error("cannot decode " + o.frames.string() + " with " + o.calib.string() + ": " +
                  e.what());
    }
  };
  const FringeDecoder decoder =
      naming([&] { return FringeDecoder(rig, frames.sequence, o.decode); });
  const double t_setup = secondsSince(start);

  start = std::chrono::steady_clock::now();
  DecodeCounts counts;
  const DepthPatch patch = naming([&] { return decoder.decode(frames, counts); });
  const double t_decode = secondsSince(start);

  start = std::chrono::steady_clock::now();
  GspOptions gsp;
  if (o.u16) gsp.depth = GspOptions::Depth::U16;
  writePatchFile(o.out, patch, gsp);
  const double t_write = secondsSince(start);

  // The mesh is of the decoded float depth (with --u16 the .gsp holds it rounded to its encoding).
  double t_mesh = 0, t_write_mesh = 0;
  std::size_t triangles = 0;
  if (!o.ply.empty()) {
    start = std::chrono::steady_clock::now();
    const CellMesh mesh = triangulate(patch, {}, o.decode.threads);
    t_mesh = secondsSince(start);
    triangles = triangleCount(mesh);
    start = std::chrono::steady_clock::now();
    writePlyMesh(o.ply, patch, mesh);
    t_write_mesh = secondsSince(start);
  }

  std::printf("gridscan decode: %s, %d frames of %dx%d at %d bits (%s)\n", o.frames.c_str(),
              int(frames.frames.size()), frames.width(), frames.height(), frames.bit_depth,
              frames.sequence.text().c_str());
  printDecodeSummary(decoder, patch, counts);
  std::printf("  wrote        %s (%ju bytes)\n", o.out.c_str(),
              std::uintmax_t(std::filesystem::file_size(o.out)));
  if (!o.ply.empty())
    std::printf("  wrote        %s (%zu triangles, %ju bytes)\n", o.ply.c_str(), triangles,
                std::uintmax_t(std::filesystem::file_size(o.ply)));
  std::printf(
      "  time         calibration %.1f ms, read frames %.1f ms, decoder setup %.1f ms, decode "
      "%.1f ms, write %.1f ms",
      1e3 * t_calib, 1e3 * t_read, 1e3 * t_setup, 1e3 * t_decode, 1e3 * t_write);
  if (!o.ply.empty())
    std::printf(", triangulate %.1f ms, write mesh %.1f ms", 1e3 * t_mesh, 1e3 * t_write_mesh);
  std::printf("\n");
}

}  // namespace

void addDecodeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "decode", "Decode a recorded frame set with a rig calibration into a .gsp patch");
  static DecodeCommandOptions options;
  options.decode.threads = 0;
  cmd->add_option("FRAMES_DIR", options.frames, "Frame-set directory (with frames.json)")
      ->required();
  cmd->add_option("--calib", options.calib, "Rig calibration file (gridscan-rig JSON)")->required();
  cmd->add_option("-o,--out", options.out, "Output patch file (.gsp)")->required();
  cmd->add_option("--ply", options.ply,
                  "Also write the patch triangulated on its grid as a binary PLY mesh");
  cmd->add_option("--threads", options.decode.threads, "Decoder threads (0 = one per core)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--min-modulation", options.decode.min_modulation,
                  "Reject pixels whose fringe modulation is below this fraction of full scale")
      ->capture_default_str();
  cmd->add_option("--min-background", options.decode.min_background,
                  "Reject pixels whose mean intensity is below this fraction of full scale")
      ->capture_default_str();
  cmd->add_option("--saturation", options.decode.saturation,
                  "A sample at or above this fraction of full scale is saturated")
      ->capture_default_str();
  cmd->add_option("--max-period-residual", options.decode.max_period_residual,
                  "Unwrapping consistency limit, as a fraction of each period")
      ->capture_default_str();
  cmd->add_flag("--u16", options.u16, "Store depth in the compact 16-bit encoding");
  cmd->callback([] { runDecode(options); });
}

}  // namespace gridscan::cli
