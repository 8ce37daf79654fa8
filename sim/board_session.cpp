#include "sim/board_session.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <variant>

#include "pipeline/core/error.h"
#include "sim/frame_set_render.h"
#include "sim/normal_rng.h"
#include "sim/scaled_sensor.h"
#include "sim/view_renderer.h"

namespace gridscan::sim {
namespace {

constexpr double kDegree = std::numbers::pi / 180;
constexpr double kGoldenAngle = 2.399963229728653;  // spreads any number of poses evenly

double fraction(double x) {
  return x - std::floor(x);
}

}  // namespace

PatternSequence boardSessionSequence() {
  return PatternSequence::parse("het:orient=vh;gamma=2.2");
}

std::vector<Pose> boardSessionPoses(const BoardSessionSpec& spec) {
  if (spec.poses < 1 || spec.poses > 1000)
    throw Error("board session: poses " + std::to_string(spec.poses) + " is outside 1..1000");
  std::vector<Pose> poses;
  for (int i = 0; i < spec.poses; ++i) {
    const double axis_angle = i * kGoldenAngle;
    const double tilt = (15 + 25 * fraction(0.5 + i * 0.618034)) * kDegree;
    const double roll = (fraction(i * 0.381966) - 0.5) * 20 * kDegree;
    const Eigen::Vector3d axis(std::cos(axis_angle), std::sin(axis_angle), 0);
    Pose pose;
    pose.rotation =
        (Eigen::AngleAxisd(tilt, axis) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    const double distance = spec.distance_mm * (0.85 + 0.3 * fraction(i * 0.7548777));
    pose.translation = {15 * std::cos(axis_angle + 2), 10 * std::sin(axis_angle + 2), distance};
    poses.push_back(pose);
  }
  return poses;
}

Scene boardSessionScene(const BoardSessionSpec& spec) {
  const Checkerboard& b = spec.board;
  Scene scene;
  scene.objects.push_back(
      {"board",
       Plane{b.cols * b.square_mm / 2 + spec.margin_mm, b.rows * b.square_mm / 2 + spec.margin_mm},
       Pose::identity(), b});
  for (const Pose& board_to_camera : boardSessionPoses(spec))
    scene.views.push_back(board_to_camera.inverse());
  return scene;
}

std::vector<Eigen::Vector3d> boardCorners(const Checkerboard& board) {
  std::vector<Eigen::Vector3d> corners;
  for (int j = 1; j < board.rows; ++j)
    for (int i = 1; i < board.cols; ++i)
      corners.emplace_back((i - 0.5 * board.cols) * board.square_mm,
                           (j - 0.5 * board.rows) * board.square_mm, 0);
  return corners;
}

struct BoardViewRenderer::State {
  ViewRenderer renderer;
  Grid<float> white_e;  // electrons of the white frame, integrated over each pixel, noise-free
  BoardViewTruth truth;
};

namespace {

constexpr int kWhiteSubsamples = 3;

const Object& boardObject(const Scene& scene) {
  for (const Object& object : scene.objects)
    if (std::holds_alternative<Checkerboard>(object.albedo)) return object;
  throw Error("board capture: scene \"" + scene.name + "\" holds no checkerboard");
}

// The white frame's electrons from a sensor of 3 x 3 times the pixels behind the same lens, each
// block of subpixels averaged into its pixel.
Grid<float> integratedWhite(const RigSpec& rig, const Scene& scene, const Pose& camera_to_world) {
  const CameraIntrinsics& c = rig.camera.intrinsics;
  RigSpec fine = withSensor(rig, c.width * kWhiteSubsamples, c.height * kWhiteSubsamples);
  fine.camera.shot_noise = false;
  fine.camera.read_noise_e = 0;
  fine.camera.bit_depth = 12;
  const FrameImage frame = ViewRenderer(fine, scene, camera_to_world).renderFlat(1, 0);
  const Image16& image = std::get<Image16>(frame);
  const double e_per_dn = fine.camera.full_well_e / (fine.camera.gain * 4095);
  Grid<float> out(c.width, c.height, 0.0f);
  for (int v = 0; v < image.height(); ++v)
    for (int u = 0; u < image.width(); ++u)
      out(u / kWhiteSubsamples, v / kWhiteSubsamples) += float(image(u, v) * e_per_dn);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] /= kWhiteSubsamples * kWhiteSubsamples;
  return out;
}

// Shot and read noise, saturation and quantisation as the renderer's (docs/simulator.md).
template <typename Pixel>
void expose(const CameraSpec& cam, const Grid<float>& electrons, std::uint64_t seed,
            Grid<Pixel>& out) {
  const float max_dn = float((1 << cam.bit_depth) - 1);
  const float dn_per_e = float(cam.gain * max_dn / cam.full_well_e);
  const float read2 = float(cam.read_noise_e * cam.read_noise_e);
  for (int v = 0; v < out.height(); ++v) {
    NormalRng rng(NormalRng::mix(seed, std::uint64_t(v)));
    for (int u = 0; u < out.width(); ++u) {
      float e = electrons(u, v);
      const float z = rng();
      e += std::sqrt((cam.shot_noise ? e : 0.0f) + read2) * z;
      out(u, v) =
          Pixel(std::clamp(std::min(e, float(cam.full_well_e)) * dn_per_e, 0.0f, max_dn) + 0.5f);
    }
  }
}

}  // namespace

BoardViewRenderer::BoardViewRenderer(const RigSpec& rig, const Scene& scene, int view) {
  const Object& board = boardObject(scene);
  const Pose& camera_to_world = scene.view(view);
  state_ = std::make_unique<State>(State{ViewRenderer(rig, scene, camera_to_world),
                                         integratedWhite(rig, scene, camera_to_world),
                                         {camera_to_world.inverse() * board.pose, {}, {}}});
  const RigModel model = rig.model();
  for (const Eigen::Vector3d& corner : boardCorners(std::get<Checkerboard>(board.albedo))) {
    const Eigen::Vector3d in_camera = state_->truth.board_to_camera * corner;
    state_->truth.camera.push_back(model.camera->project(in_camera));
    state_->truth.projector.push_back(
        model.projector.project(model.camera_to_projector * in_camera));
  }
}

BoardViewRenderer::~BoardViewRenderer() = default;
BoardViewRenderer::BoardViewRenderer(BoardViewRenderer&&) noexcept = default;
BoardViewRenderer& BoardViewRenderer::operator=(BoardViewRenderer&&) noexcept = default;

const BoardViewTruth& BoardViewRenderer::truth() const {
  return state_->truth;
}

BoardViewRender BoardViewRenderer::render(const PatternSequence& sequence,
                                          std::uint64_t seed) const {
  if (sequence.spec().orientation != FringeOrientation::kBoth)
    throw Error("board capture: pattern sequence \"" + sequence.text() +
                "\" must have both fringe orientations (orient=vh) for projector corners");
  const CameraSpec& cam = state_->renderer.rig().camera;
  BoardViewRender out{renderFrameSet(state_->renderer, sequence, seed), {}, state_->truth};
  // Its own stream, apart from every pattern's (seed + k mixed with k).
  const std::uint64_t white_seed = NormalRng::mix(seed, ~std::uint64_t(1));
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  if (cam.bit_depth == 8) {
    Image8 white(w, h);
    expose(cam, state_->white_e, white_seed, white);
    out.white = std::move(white);
  } else {
    Image16 white(w, h);
    expose(cam, state_->white_e, white_seed, white);
    out.white = std::move(white);
  }
  return out;
}

}  // namespace gridscan::sim
