// `gridscan demo`: a synthetic patch (a sphere in front of a plane, seen by the default camera),
// written as .gsp and .ply, with a summary. It stands in for the real scan until decoding exists.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "clients/cli/commands.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/ply_export.h"
#include "sim/default_rig.h"
#include "sim/sphere_on_plane.h"

namespace gridscan::cli {
namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void runDemo(const std::filesystem::path& out_dir) {
  std::filesystem::create_directories(out_dir);
  auto start = std::chrono::steady_clock::now();
  const auto camera = CameraModel::shared(sim::defaultCameraIntrinsics());
  const double t_camera = secondsSince(start);

  start = std::chrono::steady_clock::now();
  const sim::SphereOnPlane scene;
  const DepthPatch patch = sim::renderDepth(scene, camera);
  const double t_render = secondsSince(start);

  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < patch.depth().size(); ++i)
    if (!std::isnan(patch.depth()[i])) {
      lo = std::min(lo, patch.depth()[i]);
      hi = std::max(hi, patch.depth()[i]);
    }

  const auto gsp = out_dir / "demo.gsp";
  const auto ply = out_dir / "demo.ply";
  start = std::chrono::steady_clock::now();
  writePatchFile(gsp, patch);
  const double t_gsp = secondsSince(start);
  start = std::chrono::steady_clock::now();
  writePlyPoints(ply, patch);
  const double t_ply = secondsSince(start);

  const auto& c = camera->intrinsics();
  std::printf("gridscan demo: synthetic sphere-on-plane patch\n");
  std::printf("  camera       %dx%d, fx %.1f fy %.1f, centre (%.1f, %.1f), k1 %.3f k2 %.3f\n",
              c.width, c.height, c.fx, c.fy, c.cx, c.cy, c.distortion.k1, c.distortion.k2);
  std::printf("  scene        sphere r %.0f mm at z %.0f mm, plane %.0fx%.0f mm at z %.0f mm\n",
              scene.sphere_radius, scene.sphere_centre.z(), 2 * scene.plane_half_width,
              2 * scene.plane_half_height, scene.plane_z);
  std::printf("  points       %zu valid of %zu pixels, acquisition ratio e = %.3f\n",
              patch.validCount(), patch.depth().size(), patch.acquisitionRatio());
  std::printf("  depth        %.3f .. %.3f mm\n", lo, hi);
  std::printf("  wrote        %s (%ju bytes), %s (%ju bytes)\n", gsp.c_str(),
              std::uintmax_t(std::filesystem::file_size(gsp)), ply.c_str(),
              std::uintmax_t(std::filesystem::file_size(ply)));
  std::printf("  time         ray table %.1f ms, render %.1f ms, gsp %.1f ms, ply %.1f ms\n",
              1e3 * t_camera, 1e3 * t_render, 1e3 * t_gsp, 1e3 * t_ply);
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto* demo = app.add_subcommand("demo", "Make a synthetic patch and write it as .gsp and .ply");
  static std::filesystem::path out_dir = "out";
  demo->add_option("--out", out_dir, "Output directory")->capture_default_str();
  demo->callback([] { runDemo(out_dir); });
}

}  // namespace gridscan::cli
