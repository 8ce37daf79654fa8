// `gridscan sim render`: one view of a simulated scene as a frame set (frames.json and one PNG per
// pattern, pipeline/io/frame_set_file.h, so `gridscan decode DIR --calib DIR/rig.json` reads it),
// and beside the frames the truth (depth as .gsp, projector coordinates and the pixel states as
// PNG, the rig as a gridscan-rig file, the rest in render.json). Everything appears at once: the
// directory is staged beside its destination and renamed into place. With --session it renders
// every view of a board scene as a board capture session (pipeline/io/board_session_file.h), the
// input of `gridscan calibrate solve`, with each view's truth beside its frames.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "clients/cli/commands.h"
#include "clients/cli/depth_error.h"
#include "clients/cli/mesh_error.h"
#include "pipeline/core/error.h"
#include "pipeline/decode/frame_set.h"
#include "pipeline/io/board_session_file.h"
#include "pipeline/io/calibration_file.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/frame_set_file.h"
#include "pipeline/io/gsp_file.h"
#include "pipeline/io/ply_read.h"
#include "pipeline/io/png_image.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/board_session.h"
#include "sim/frame_set_render.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"

namespace gridscan::cli {
namespace {

struct RenderOptions {
  std::string scene = "part";
  int view = 0;
  std::filesystem::path out = "out/sim";
  std::string patterns = "het";
  std::uint64_t seed = 1;
  int bits = 8;
  bool no_noise = false;
  double exposure_us = sim::CameraSpec().exposure_us;
  bool session = false;
  bool patterns_given = false;
};

// Projector coordinates in 16-bit PNG: value = (c + 1) * 32, so 1/32 px steps and 0 = no value.
constexpr double kCoordScale = 32;

Image16 coordinateImage(const Grid<float>& coord) {
  Image16 out(coord.width(), coord.height(), 0);
  for (std::size_t i = 0; i < coord.size(); ++i)
    if (!std::isnan(coord[i])) out[i] = std::uint16_t(std::lround((coord[i] + 1) * kCoordScale));
  return out;
}

// Re-throws `body`'s gridscan::Error with the option that caused it in front.
template <typename Body>
auto forOption(const char* option, Body body) {
  try {
    return body();
  } catch (const Error& e) {
    throw Error(std::string(option) + ": " + e.what());
  }
}

nlohmann::ordered_json poseJson(const Pose& pose) {
  nlohmann::ordered_json rotation = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rotation.push_back(pose.rotation(r, c));
  return {{"rotation", rotation},
          {"translation", {pose.translation.x(), pose.translation.y(), pose.translation.z()}}};
}

nlohmann::ordered_json pixelsJson(const std::vector<Eigen::Vector2d>& pixels) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const Eigen::Vector2d& p : pixels) out.push_back({p.x(), p.y()});
  return out;
}

// Every view of the scene, each as a board view with its truth (truth.json) beside the frames,
// then the truth rig and the session index.
void runSession(const RenderOptions& o, const sim::Scene& scene, const PatternSequence& sequence,
                const sim::RigSpec& rig) {
  const sim::Checkerboard* board = nullptr;
  for (const sim::Object& object : scene.objects)
    if (const auto* b = std::get_if<sim::Checkerboard>(&object.albedo)) board = board ? board : b;
  if (!board)
    throw Error("--session: scene \"" + scene.name +
                "\" holds no checkerboard (use board-session)");
  BoardSessionIndex index{{board->cols - 1, board->rows - 1, board->square_mm}, {}};
  for (int view = 0; view < int(scene.views.size()); ++view) {
    const sim::BoardViewRender render = forOption("--patterns", [&] {
      return sim::BoardViewRenderer(rig, scene, view)
          .render(sequence, o.seed + std::uint64_t(view) * 1000);
    });
    char name[32];
    std::snprintf(name, sizeof name, "view_%02d", view);
    const nlohmann::ordered_json truth = {
        {"board_to_camera", poseJson(render.truth.board_to_camera)},
        {"corners_camera", pixelsJson(render.truth.camera)},
        {"corners_projector", pixelsJson(render.truth.projector)},
        {"noise_seed", o.seed + std::uint64_t(view) * 1000}};
    writeBoardView(o.out / name, render.frames, render.white, [&](const std::filesystem::path& d) {
      writeFileAtomically(d / "truth.json", truth.dump(2) + "\n");
    });
    index.views.push_back(name);
    std::printf("  %s: %d frames and a white frame\n", name, sequence.count());
  }
  saveRig(o.out / "truth_rig.json", rig.model());
  writeBoardSessionIndex(o.out, index);
  std::printf("gridscan sim render: board session of %zu views (%s), wrote %s\n",
              index.views.size(), sequence.text().c_str(), o.out.c_str());
}

void runRender(const RenderOptions& o) {
  const sim::Scene scene = forOption("--scene", [&] { return sim::namedScene(o.scene); });
  const Pose camera_to_world = forOption("--view", [&] { return scene.view(o.view); });
  const PatternSequence sequence =
      o.session && !o.patterns_given
          ? sim::boardSessionSequence()
          : forOption("--patterns", [&] { return PatternSequence::parse(o.patterns); });
  sim::RigSpec rig;
  rig.camera.bit_depth = o.bits;
  rig.camera.exposure_us = o.exposure_us;
  if (o.no_noise) rig.camera.shot_noise = false, rig.camera.read_noise_e = 0;
  forOption("--exposure-us", [&] { rig.validate("sim rig"); });
  if (o.session) return runSession(o, scene, sequence, rig);
  const sim::ViewRenderer renderer(rig, scene, camera_to_world);

  FrameSet frames = sim::renderFrameSet(renderer, sequence, o.seed);
  frames.metadata.view = std::uint32_t(o.view);
  nlohmann::ordered_json patterns = nlohmann::ordered_json::array();
  for (int k = 0; k < sequence.count(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%02d.png", k);
    const PatternInfo& info = sequence.info(k);
    patterns.push_back({{"file", name},
                        {"kind", patternKindName(info.kind)},
                        {"axis", info.axis == PatternAxis::kU ? "u" : "v"},
                        {"frequency", info.frequency},
                        {"step", info.step},
                        {"phase_offset", info.phase_offset},
                        {"period", info.period},
                        {"gray_bit", info.gray_bit}});
  }

  const sim::ViewTruth& truth = renderer.truth();
  const nlohmann::ordered_json info = {
      {"scene", scene.name},
      {"view", o.view},
      {"camera_to_world", poseJson(camera_to_world)},
      {"pattern_sequence", sequence.text()},
      {"noise_seed", o.seed},
      {"noise_seeds", "pattern k is rendered with noise_seed + k"},
      {"camera",
       {{"bit_depth", rig.camera.bit_depth},
        {"exposure_us", rig.camera.exposure_us},
        {"gain", rig.camera.gain},
        {"full_well_e", rig.camera.full_well_e},
        {"read_noise_e", rig.camera.read_noise_e},
        {"shot_noise", rig.camera.shot_noise}}},
      {"projector",
       {{"gamma", rig.projector.gamma},
        {"blur_sigma_px", rig.projector.blur_sigma_px},
        {"black_level", rig.projector.black_level},
        {"contrast", rig.projector.contrast},
        {"brightness_e_per_us", rig.projector.brightness_e_per_us},
        {"reference_distance_mm", rig.projector.reference_distance_mm}}},
      {"ambient_e_per_us", rig.ambient_e_per_us},
      {"frames", "frames.json (the frame set; gridscan decode reads it)"},
      {"patterns", patterns},
      {"truth",
       {{"rig", "rig.json"},
        {"depth", "truth_depth.gsp"},
        {"projector_u", "truth_projector_u.png: 16-bit, u_p = value / 32 - 1, 0 = not valid"},
        {"projector_v", "truth_projector_v.png: 16-bit, v_p = value / 32 - 1, 0 = not valid"},
        {"mask", "truth_mask.png: 0 no surface, 127 unlit (shadow), 255 valid"},
        {"valid_pixels", truth.depth.validCount()}}},
  };

  // The truth goes into the staged directory with the frames, so all of it appears at once.
  writeFrameSet(o.out, frames, [&](const std::filesystem::path& dir) {
    DepthPatch depth(truth.depth.cameraPtr(), Grid<float>(truth.depth.depth()));
    depth.setPose(camera_to_world);
    depth.metadata().view = std::uint32_t(o.view);
    depth.metadata().pattern = sequence.text();
    depth.metadata().exposure_us = rig.camera.exposure_us;
    writePatchFile(dir / "truth_depth.gsp", depth);
    writePng(dir / "truth_projector_u.png", coordinateImage(truth.projector_u));
    writePng(dir / "truth_projector_v.png", coordinateImage(truth.projector_v));
    Image8 mask(truth.state.width(), truth.state.height());
    for (std::size_t i = 0; i < mask.size(); ++i)
      mask[i] = std::uint8_t(truth.state[i]) * 127 + (truth.state[i] == sim::PixelState::kValid);
    writePng(dir / "truth_mask.png", mask);
    saveRig(dir / "rig.json", rig.model());
    writeFileAtomically(dir / "render.json", info.dump(2) + "\n");
  });

  std::printf("gridscan sim render: scene %s, view %d, %d patterns (%s)\n", scene.name.c_str(),
              o.view, sequence.count(), sequence.text().c_str());
  std::printf("  valid pixels %zu of %zu, wrote %s\n", truth.depth.validCount(),
              truth.depth.depth().size(), o.out.c_str());
}

// The true rig of a gridscan-simcam with this sensor, as the calibration a daemon decodes with.
void runRig(const std::string& sensor, const std::filesystem::path& out) {
  const sim::RigSpec rig = forOption("--sensor", [&] { return sim::withSensor({}, sensor); });
  saveRig(out, rig.model());
  std::printf("gridscan sim rig: the simulated rig with a %dx%d camera, wrote %s\n",
              rig.camera.intrinsics.width, rig.camera.intrinsics.height, out.c_str());
}

// Each patch against the truth of its view (its metadata's) of `scene`, on the default rig with
// the patch's sensor size: one line per patch, and exit 1 when a patch does not fit the scene.
void runCheck(const std::string& scene_spec, const std::vector<std::filesystem::path>& patches) {
  const sim::Scene scene = forOption("--scene", [&] { return sim::namedScene(scene_spec); });
  std::printf("gridscan sim check: %zu patches against the truth of scene %s (%zu views)\n",
              patches.size(), scene_spec.c_str(), scene.views.size());
  std::printf("  %-4s %9s %7s %9s %8s %8s %8s %8s  %s\n", "view", "points", "e", "truth e",
              "missed", "RMS um", "p99 um", "max um", "wrong");
  for (const std::filesystem::path& path : patches) {
    const DepthPatch patch = readPatchFile(path);
    const int view = int(patch.metadata().view);
    if (view >= int(scene.views.size()))
      throw Error(path.string() + ": view " + std::to_string(view) + " is not one of scene " +
                  scene_spec + "'s " + std::to_string(scene.views.size()) + " views");
    const sim::RigSpec rig = sim::withSensor({}, patch.width(), patch.height());
    const sim::ViewRenderer renderer(rig, scene, view);
    const DepthPatch& truth = renderer.truth().depth;
    const DepthError e = depthError(patch.depth(), truth.depth());
    const double pixels = double(patch.depth().size());
    std::printf("  %-4d %9zu %7.3f %9.3f %8zu %8.1f %8.1f %8.1f  %zu\n", view, patch.validCount(),
                double(patch.validCount()) / pixels, double(truth.validCount()) / pixels,
                e.truth_only, e.rms_um, e.p99_um, e.max_um, e.decoded_only);
  }
  std::printf(
      "  (e: valid points over pixels; missed: valid in the truth, not decoded; wrong: decoded "
      "where the truth has no surface)\n");
}

// A merged mesh against the truth surface of `scene`: its vertices' distances along their normals.
void runCheckMesh(const std::string& scene_spec, const std::filesystem::path& path) {
  const sim::Scene scene = forOption("--scene", [&] { return sim::namedScene(scene_spec); });
  const PlyData mesh = readPly(path);
  const MeshError e = meshError(mesh, scene);
  std::printf("gridscan sim check-mesh: %s against the truth surface of scene %s\n", path.c_str(),
              scene_spec.c_str());
  std::printf("  vertices %zu, %zu measured (a surface within 1 mm along the normal)\n", e.vertices,
              e.measured);
  std::printf("  distance to the truth: RMS %.1f um, p99 %.1f um, max %.1f um\n", e.rms_um,
              e.p99_um, e.max_um);
}

}  // namespace

void addSimCommand(CLI::App& app) {
  auto* sim = app.add_subcommand("sim", "The simulated rig");
  sim->require_subcommand(1);
  auto* render =
      sim->add_subcommand("render", "Render one view as a decodable frame set, with its truth");
  static RenderOptions options;
  std::string scenes;
  for (const std::string& name : sim::sceneNames()) scenes += (scenes.empty() ? "" : ", ") + name;
  render->add_option("--scene", options.scene, "Scene spec NAME[:key=value;...] (" + scenes + ")")
      ->capture_default_str();
  render->add_option("--view", options.view, "View index of the scene")->capture_default_str();
  render->add_option("--out", options.out, "Output directory")->capture_default_str();
  auto* patterns =
      render->add_option("--patterns", options.patterns,
                         "Pattern sequence text, e.g. "
                         "het:steps=4;periods=20,22,24 (codecs het, nt, gray); with --session "
                         "het:orient=vh;gamma=2.2");
  patterns->capture_default_str();
  render->add_option("--seed", options.seed, "Noise seed")->capture_default_str();
  render->add_option("--bits", options.bits, "Camera bit depth")
      ->check(CLI::IsMember({8, 12}))
      ->capture_default_str();
  render->add_option("--exposure-us", options.exposure_us, "Exposure time in microseconds")
      ->capture_default_str();
  render->add_flag("--no-noise", options.no_noise, "Turn off shot and read noise");
  render->add_flag("--session", options.session,
                   "Render every view of a board scene as a board capture session (both fringe "
                   "orientations and a white frame per view), e.g. --scene board-session:poses=12");
  render->callback([patterns] {
    options.patterns_given = patterns->count() > 0;
    runRender(options);
  });

  auto* rig = sim->add_subcommand(
      "rig", "Write the simulated rig's true model (a gridscan-simcam's, at a sensor size)");
  static std::string rig_sensor;
  static std::filesystem::path rig_out = "rig.json";
  rig->add_option("--sensor", rig_sensor, "Sensor WIDTHxHEIGHT (default: the rig's 1280x1024)");
  rig->add_option("-o,--out", rig_out, "The gridscan-rig file to write")->capture_default_str();
  rig->callback([] { runRig(rig_sensor, rig_out); });

  auto* check = sim->add_subcommand(
      "check", "Compare patches of a simulated scene with the truth of their views");
  static std::string check_scene = "part";
  static std::vector<std::filesystem::path> check_patches;
  check->add_option("--scene", check_scene, "The scene the patches were scanned from")
      ->capture_default_str();
  check->add_option("patches", check_patches, "The .gsp files")->required();
  check->callback([] { runCheck(check_scene, check_patches); });

  auto* check_mesh = sim->add_subcommand(
      "check-mesh", "Compare a mesh (gridscan process's) with a simulated scene's truth surface");
  static std::string mesh_scene = "part";
  static std::filesystem::path mesh_path;
  check_mesh->add_option("--scene", mesh_scene, "The scene the mesh was scanned from")
      ->capture_default_str();
  check_mesh->add_option("mesh", mesh_path, "The .ply mesh, world frame")->required();
  check_mesh->callback([] { runCheckMesh(mesh_scene, mesh_path); });
}

}  // namespace gridscan::cli
