#include "sim/view_renderer.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"
#include "sim/normal_rng.h"
#include "sim/projector_light.h"
#include "sim/ray_caster.h"

namespace gridscan::sim {

struct ViewRenderer::State {
  RigSpec rig;
  Pose camera_to_world;
  ViewTruth truth;
  // Per camera pixel, from the ray cast: the projector coordinates (0 where unlit, which reads
  // inside every light table), albedo * cos(theta_p) * (reference / r_p)^2 where lit (else 0), and
  // the albedo where a surface is seen (else 0).
  Grid<float> coord_u, coord_v, lit_gain, albedo;
  LightTable table_u, table_v;
};

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

ViewTruth emptyTruth(const std::shared_ptr<const CameraModel>& camera,
                     const Pose& camera_to_world) {
  const int w = camera->width(), h = camera->height();
  ViewTruth truth{DepthPatch(camera), Grid<float>(w, h, kNaN), Grid<float>(w, h, kNaN),
                  Grid<std::array<float, 3>>(w, h, {kNaN, kNaN, kNaN}),
                  Grid<PixelState>(w, h, PixelState::kNoSurface)};
  truth.depth.setPose(camera_to_world);
  return truth;
}

// Runs body(v) for every row, split into bands over the machine's cores.
template <typename Body>
void forEachRow(int height, Body body) {
  const int threads = std::clamp(int(std::thread::hardware_concurrency()), 1, 64);
  std::exception_ptr failure;
  std::mutex mutex;
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      try {
        for (int v = t; v < height; v += threads) body(v);
      } catch (...) {
        std::lock_guard lock(mutex);
        failure = std::current_exception();
      }
    });
  for (std::thread& thread : pool) thread.join();
  if (failure) std::rethrow_exception(failure);
}

// The projector's undistorted (normalized) bounding box over its image, with a margin: points
// outside it cannot be lit, and projecting them would fold back through the distortion polynomial.
Eigen::Vector4d projectorFrustum(const CameraIntrinsics& p) {
  Eigen::Vector4d box(1e9, 1e9, -1e9, -1e9);
  for (int k = 0; k <= 64; ++k) {
    const double s = k / 64.0;
    for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(-0.5 + s * p.width, -0.5),
                                         Eigen::Vector2d(-0.5 + s * p.width, p.height - 0.5),
                                         Eigen::Vector2d(-0.5, -0.5 + s * p.height),
                                         Eigen::Vector2d(p.width - 0.5, -0.5 + s * p.height)}) {
      const Eigen::Vector2d n = p.normalizedFromPixel(pixel);
      box = {std::min(box[0], n.x()), std::min(box[1], n.y()), std::max(box[2], n.x()),
             std::max(box[3], n.y())};
    }
  }
  const double mx = 0.05 * (box[2] - box[0]), my = 0.05 * (box[3] - box[1]);
  return {box[0] - mx, box[1] - my, box[2] + mx, box[3] + my};
}

void castView(ViewRenderer::State& s, const Scene& scene) {
  const RayCaster caster(scene);
  const CameraModel& camera = s.truth.depth.camera();
  const CameraIntrinsics& projector = s.rig.projector.intrinsics;
  const Eigen::Matrix3d& r_cw = s.camera_to_world.rotation;
  const Eigen::Vector3d& eye = s.camera_to_world.translation;
  const Pose& c2p = s.rig.camera_to_projector;
  const Eigen::Vector3d projector_centre = c2p.inverse().translation;  // camera frame
  const Eigen::Vector4d frustum = projectorFrustum(projector);
  const double reference = s.rig.projector.reference_distance_mm;

  forEachRow(camera.height(), [&](int v) {
    for (int u = 0; u < camera.width(); ++u) {
      const Eigen::Vector3d ray = camera.ray(u, v).cast<double>();
      const Eigen::Vector3d direction = r_cw * ray;
      const auto hit = caster.nearest(eye, direction, 0, std::numeric_limits<double>::infinity());
      if (!hit) continue;
      const Object& object = scene.objects[std::size_t(hit->object)];
      const Eigen::Vector3d world = eye + hit->t * direction;
      const double albedo = albedoAt(object.albedo, object.pose.inverse() * world);
      s.albedo(u, v) = float(albedo);
      s.truth.state(u, v) = PixelState::kUnlit;

      const Eigen::Vector3d point = ray * hit->t;  // camera frame; z = t since ray.z = 1
      const Eigen::Vector3d normal = r_cw.transpose() * hit->normal;
      const Eigen::Vector3d in_projector = c2p * point;
      if (in_projector.z() <= 0) continue;
      const double nx = in_projector.x() / in_projector.z(),
                   ny = in_projector.y() / in_projector.z();
      if (nx < frustum[0] || ny < frustum[1] || nx > frustum[2] || ny > frustum[3]) continue;
      const Eigen::Vector2d pixel = projector.project(in_projector);
      if (!(pixel.x() >= -0.5 && pixel.x() < projector.width - 0.5 && pixel.y() >= -0.5 &&
            pixel.y() < projector.height - 0.5))
        continue;
      Eigen::Vector3d to_projector = projector_centre - point;
      const double distance = to_projector.norm();
      to_projector /= distance;
      const double cos_theta = normal.dot(to_projector);
      if (cos_theta <= 0) continue;
      // Leave the surface by a hair so the shadow ray does not hit its own start.
      const double eps = 2e-5 * hit->t;
      if (caster.occluded(world + eps * hit->normal, r_cw * to_projector, 0, distance - 2 * eps))
        continue;

      s.truth.state(u, v) = PixelState::kValid;
      s.truth.depth.depth()(u, v) = float(hit->t);
      s.truth.projector_u(u, v) = float(pixel.x());
      s.truth.projector_v(u, v) = float(pixel.y());
      s.truth.normal(u, v) = {float(normal.x()), float(normal.y()), float(normal.z())};
      s.coord_u(u, v) = float(pixel.x());
      s.coord_v(u, v) = float(pixel.y());
      s.lit_gain(u, v) =
          float(albedo * cos_theta * (reference / distance) * (reference / distance));
    }
  });
}

// One camera image from a light table: the per-pixel shading, noise and quantisation.
template <bool kNoisy, typename Pixel>
void shade(const ViewRenderer::State& s, const std::vector<float>& table, const LightTable& layout,
           const Grid<float>& coord, std::uint64_t frame_seed, GridView<Pixel> out) {
  const CameraSpec& cam = s.rig.camera;
  const float projector_e = float(cam.exposure_us * s.rig.projector.brightness_e_per_us);
  const float ambient_e = float(cam.exposure_us * s.rig.ambient_e_per_us);
  const float max_dn = float((1 << cam.bit_depth) - 1);
  const float dn_per_e = float(cam.gain * max_dn / cam.full_well_e);
  const float full_well = float(cam.full_well_e);
  const float shot = cam.shot_noise ? 1.0f : 0.0f;
  const float read2 = float(cam.read_noise_e * cam.read_noise_e);
  const float scale = LightTable::kSubsamples, offset = layout.offset();
  const float* light = table.data();
  std::vector<float> z(kNoisy ? std::size_t(out.width()) : 0);
  for (int v = 0; v < out.height(); ++v) {
    if constexpr (kNoisy) {
      NormalRng rng(NormalRng::mix(frame_seed, std::uint64_t(v)));
      for (float& sample : z) sample = rng();
    }
    const float* c = coord.row(v);
    const float* gain = s.lit_gain.row(v);
    const float* albedo = s.albedo.row(v);
    Pixel* row = out.row(v);
    for (int u = 0; u < out.width(); ++u) {
      float e = projector_e * gain[u] * LightTable::at(light, c[u] * scale + offset) +
                ambient_e * albedo[u];
      if constexpr (kNoisy) e += std::sqrt(shot * e + read2) * z[std::size_t(u)];
      const float dn = std::clamp(std::min(e, full_well) * dn_per_e, 0.0f, max_dn);
      row[u] = Pixel(dn + 0.5f);
    }
  }
}

template <typename Pixel>
void renderTable(const ViewRenderer::State& s, const std::vector<float>& table, PatternAxis axis,
                 std::uint64_t frame_seed, GridView<Pixel> out) {
  const int bits = s.rig.camera.bit_depth;
  if ((sizeof(Pixel) == 1) != (bits == 8))
    throw Error("sim render: the camera has " + std::to_string(bits) +
                " bits, so it renders into " + (bits == 8 ? "8" : "16") + "-bit pixels, not " +
                std::to_string(8 * sizeof(Pixel)) + "-bit ones");
  if (out.width() != s.coord_u.width() || out.height() != s.coord_u.height())
    throw Error("sim render: the output is " + std::to_string(out.width()) + "x" +
                std::to_string(out.height()) + ", the camera " + std::to_string(s.coord_u.width()) +
                "x" + std::to_string(s.coord_u.height()));
  const bool along_u = axis == PatternAxis::kU;
  const LightTable& layout = along_u ? s.table_u : s.table_v;
  const Grid<float>& coord = along_u ? s.coord_u : s.coord_v;
  if (s.rig.camera.shot_noise || s.rig.camera.read_noise_e > 0)
    shade<true>(s, table, layout, coord, frame_seed, out);
  else
    shade<false>(s, table, layout, coord, frame_seed, out);
}

std::vector<float> patternTable(const ViewRenderer::State& s, const PatternSequence& sequence,
                                int k) {
  const CameraIntrinsics& p = s.rig.projector.intrinsics;
  if (sequence.spec().width != p.width || sequence.spec().height != p.height)
    throw Error("sim render: pattern sequence \"" + sequence.text() + "\" is for a " +
                std::to_string(sequence.spec().width) + "x" +
                std::to_string(sequence.spec().height) + " projector, the rig's is " +
                std::to_string(p.width) + "x" + std::to_string(p.height));
  const PatternInfo& info = sequence.info(k);
  std::vector<float> table;
  (info.axis == PatternAxis::kU ? s.table_u : s.table_v)
      .build(projectorLight(s.rig.projector, sequence.profile(k), sequence.maxLevel()), table);
  return table;
}

FrameImage emptyFrame(const ViewRenderer::State& s) {
  const int w = s.coord_u.width(), h = s.coord_u.height();
  if (s.rig.camera.bit_depth == 8) return Image8(w, h);
  return Image16(w, h);
}

}  // namespace

ViewRenderer::ViewRenderer(const RigSpec& rig, const Scene& scene, const Pose& camera_to_world) {
  rig.validate("sim rig");
  if (!camera_to_world.isRigid())
    throw Error("sim render: camera_to_world is not a rigid transform");
  const auto camera = CameraModel::shared(rig.camera.intrinsics);
  const int w = camera->width(), h = camera->height();
  state_.reset(new State{rig, camera_to_world, emptyTruth(camera, camera_to_world),
                         Grid<float>(w, h, 0.0f), Grid<float>(w, h, 0.0f), Grid<float>(w, h, 0.0f),
                         Grid<float>(w, h, 0.0f),
                         LightTable(rig.projector.intrinsics.width, rig.projector.blur_sigma_px),
                         LightTable(rig.projector.intrinsics.height, rig.projector.blur_sigma_px)});
  castView(*state_, scene);
}

ViewRenderer::ViewRenderer(const RigSpec& rig, const Scene& scene, int view)
    : ViewRenderer(rig, scene, scene.view(view)) {}

ViewRenderer::~ViewRenderer() = default;
ViewRenderer::ViewRenderer(ViewRenderer&&) noexcept = default;
ViewRenderer& ViewRenderer::operator=(ViewRenderer&&) noexcept = default;

FrameImage ViewRenderer::render(const PatternSequence& sequence, int k,
                                std::uint64_t noise_seed) const {
  FrameImage frame = emptyFrame(*state_);
  std::visit([&](auto& image) { render(sequence, k, noise_seed, image.view()); }, frame);
  return frame;
}

void ViewRenderer::render(const PatternSequence& sequence, int k, std::uint64_t noise_seed,
                          GridView<std::uint8_t> out) const {
  renderTable(*state_, patternTable(*state_, sequence, k), sequence.info(k).axis,
              NormalRng::mix(noise_seed, std::uint64_t(k)), out);
}

void ViewRenderer::render(const PatternSequence& sequence, int k, std::uint64_t noise_seed,
                          GridView<std::uint16_t> out) const {
  renderTable(*state_, patternTable(*state_, sequence, k), sequence.info(k).axis,
              NormalRng::mix(noise_seed, std::uint64_t(k)), out);
}

FrameImage ViewRenderer::renderFlat(double drive, std::uint64_t noise_seed) const {
  if (!(drive >= 0 && drive <= 1))
    throw Error("sim render: flat drive " + formatNumber(drive) + " is outside 0..1");
  const State& s = *state_;
  std::vector<float> table;
  s.table_u.build(std::vector<float>(std::size_t(s.table_u.extent()),
                                     float(projectorLight(s.rig.projector, drive))),
                  table);
  FrameImage frame = emptyFrame(s);
  const std::uint64_t seed = NormalRng::mix(noise_seed, ~std::uint64_t(0));  // pattern index -1
  std::visit([&](auto& image) { renderTable(s, table, PatternAxis::kU, seed, image.view()); },
             frame);
  return frame;
}

void ViewRenderer::setShading(const RigSpec& rig) {
  rig.validate("sim rig");
  if (!rig.sameGeometry(state_->rig))
    throw Error(
        "sim render: setShading needs the rig the view was cast with; its intrinsics or "
        "camera_to_projector differ");
  state_->table_u = LightTable(rig.projector.intrinsics.width, rig.projector.blur_sigma_px);
  state_->table_v = LightTable(rig.projector.intrinsics.height, rig.projector.blur_sigma_px);
  state_->rig = rig;
}

const ViewTruth& ViewRenderer::truth() const {
  return state_->truth;
}
const RigSpec& ViewRenderer::rig() const {
  return state_->rig;
}
const Pose& ViewRenderer::cameraToWorld() const {
  return state_->camera_to_world;
}

}  // namespace gridscan::sim
