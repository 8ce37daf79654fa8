// The C++ side of the Python package's tests: what the Python reader is checked against.
//
//   gsp_tool truth W H VIEWS VIEW OUT.gsp   the simulator's truth depth of view VIEW of a
//   VIEWS-view
//                                           scan of the part scene on a W x H sensor, as
//                                           gridscand's test compares it (tests/daemon/gridscand),
//                                           as a .gsp
//   gsp_tool reencode IN.gsp OUT.gsp [u16] [raw]   IN re-encoded by the C++ writer
//   gsp_tool dump IN.gsp DIR                what the C++ reader reads from IN: DIR/depth.f32,
//                                           confidence.f32, texture.f32 (when present), rays_x.f32,
//                                           rays_y.f32 (the ray table), points.f32
//                                           (DepthPatch::point of each valid pixel, row-major, x y
//                                           z) and fields.json
// Grids are raw little-endian float32, row-major. Errors go to stderr with exit status 1.
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/io/gsp_file.h"
#include "sim/rig_spec.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"

namespace {

using gridscan::DepthPatch;
using gridscan::Grid;

constexpr int kSceneViews = 8;  // the part scene's turntable, as gridscand's stage turns it

void writeFloats(const std::filesystem::path& path, const float* data, std::size_t count) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(count * sizeof(float)));
  if (!out) throw gridscan::Error(path.string() + ": cannot write");
}

void writeGrid(const std::filesystem::path& path, const Grid<float>& grid) {
  writeFloats(path, grid.data(), grid.size());
}

void dump(const std::filesystem::path& in, const std::filesystem::path& dir) {
  const DepthPatch patch = gridscan::readPatchFile(in);
  std::filesystem::create_directories(dir);
  writeGrid(dir / "depth.f32", patch.depth());
  if (patch.confidence()) writeGrid(dir / "confidence.f32", *patch.confidence());
  if (patch.texture()) writeGrid(dir / "texture.f32", *patch.texture());
  writeGrid(dir / "rays_x.f32", patch.camera().rayX());
  writeGrid(dir / "rays_y.f32", patch.camera().rayY());
  std::vector<float> points;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u)
      if (patch.valid(u, v)) {
        const Eigen::Vector3f p = patch.point(u, v);
        points.insert(points.end(), {p.x(), p.y(), p.z()});
      }
  writeFloats(dir / "points.f32", points.data(), points.size());

  const gridscan::CameraIntrinsics& c = patch.camera().intrinsics();
  const gridscan::Distortion& d = c.distortion;
  const auto& r = patch.pose().rotation;
  const auto& t = patch.pose().translation;
  const gridscan::PatchMetadata& m = patch.metadata();
  const nlohmann::json fields = {
      {"camera",
       {{"width", c.width},
        {"height", c.height},
        {"fx", c.fx},
        {"fy", c.fy},
        {"cx", c.cx},
        {"cy", c.cy},
        {"distortion", {d.k1, d.k2, d.p1, d.p2, d.k3}}}},
      {"rotation",
       {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)}},
      {"translation", {t.x(), t.y(), t.z()}},
      {"metadata",
       {{"patch_id", m.patch_id},
        {"scan_id", m.scan_id},
        {"view", m.view},
        {"timestamp_ns", m.timestamp_ns},
        {"exposure_us", m.exposure_us},
        {"pattern", m.pattern}}},
      {"valid_count", patch.validCount()},
      {"channels",
       {{"confidence", patch.confidence() != nullptr}, {"texture", patch.texture() != nullptr}}}};
  std::ofstream(dir / "fields.json") << fields.dump();
}

int run(const std::vector<std::string>& args) {
  if (args.size() == 6 && args[0] == "truth") {
    const int width = std::stoi(args[1]), height = std::stoi(args[2]);
    const int views = std::stoi(args[3]), view = std::stoi(args[4]);
    const gridscan::sim::RigSpec rig =
        gridscan::sim::withSensor(gridscan::sim::RigSpec{}, width, height);
    // gridscand's view k of an N-view scan is the scene's view k * 8 / N.
    const gridscan::sim::ViewRenderer renderer(rig, gridscan::sim::namedScene("part"),
                                               view * kSceneViews / views);
    gridscan::writePatchFile(args[5], renderer.truth().depth);
    return 0;
  }
  if (args.size() >= 3 && args.size() <= 5 && args[0] == "reencode") {
    gridscan::GspOptions options;
    for (std::size_t i = 3; i < args.size(); ++i) {
      if (args[i] == "u16")
        options.depth = gridscan::GspOptions::Depth::U16;
      else if (args[i] == "raw")
        options.compress = false;
      else
        throw gridscan::Error("reencode: unknown option '" + args[i] + "'");
    }
    gridscan::writePatchFile(args[2], gridscan::readPatchFile(args[1]), options);
    return 0;
  }
  if (args.size() == 3 && args[0] == "dump") {
    dump(args[1], args[2]);
    return 0;
  }
  std::fprintf(stderr,
               "usage: gsp_tool truth W H VIEWS VIEW OUT | reencode IN OUT [u16] [raw] | "
               "dump IN DIR\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gsp_tool: %s\n", e.what());
    return 1;
  }
}
