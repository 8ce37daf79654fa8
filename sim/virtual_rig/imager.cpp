#include "sim/virtual_rig/imager.h"

#include <cmath>
#include <string>
#include <utility>
#include <variant>

#include "pipeline/core/error.h"

namespace gridscan::sim {
namespace {

// A 12-bit sensor's values at the top of a 16-bit word.
constexpr int kMono16Shift = 4;

template <typename T>
Grid<T> window(const Grid<T>& full, const Shot& shot, int shift) {
  Grid<T> out(shot.width, shot.height);
  for (int v = 0; v < shot.height; ++v) {
    const T* src = full.row(shot.offset_y + v) + shot.offset_x;
    T* dst = out.row(v);
    for (int u = 0; u < shot.width; ++u) dst[u] = T(src[u] << shift);
  }
  return out;
}

}  // namespace

Imager::Imager(const RigSpec& rig, Scene scene) : rig_(rig), scene_(std::move(scene)) {
  rig_.validate("simulated camera rig");
  if (scene_.views.empty()) throw Error("scene '" + scene_.name + "' has no views");
}

void Imager::checkSettings(std::string_view who, double exposure_us, double gain_db) {
  if (!(exposure_us >= kMinExposureUs && exposure_us <= kMaxExposureUs))
    throw Error(std::string(who) + ": exposure " + std::to_string(exposure_us) +
                " us is outside 10 .. 10000000 us");
  if (!(gain_db >= 0 && gain_db <= kMaxGainDb))
    throw Error(std::string(who) + ": gain " + std::to_string(gain_db) +
                " dB is outside 0 .. 10 dB");
}

void Imager::checkView(int view) const {
  if (view < 0 || view >= viewCount())
    throw Error("simulated camera: view " + std::to_string(view) + " is outside 0.." +
                std::to_string(viewCount() - 1) + " of scene '" + scene_.name + "'");
}

void Imager::prepare(int view) const {
  checkView(view);
  {
    std::lock_guard lock(mutex_);
    if (renderers_.count(view)) return;
  }
  // Cast outside the lock, so frames of the views already cast go on meanwhile.
  ViewRenderer cast(rig_, scene_, view);
  std::lock_guard lock(mutex_);
  renderers_.emplace(view, std::move(cast));  // a no-op if another thread was first
}

ViewRenderer& Imager::rendererOf(int view) const {
  auto it = renderers_.find(view);
  if (it == renderers_.end()) it = renderers_.emplace(view, ViewRenderer(rig_, scene_, view)).first;
  return it->second;
}

const ViewRenderer& Imager::viewRenderer(int view) const {
  checkView(view);
  std::lock_guard lock(mutex_);
  return rendererOf(view);
}

FrameImage Imager::render(const Shot& shot) const {
  if (shot.width < 1 || shot.height < 1 || shot.offset_x < 0 || shot.offset_y < 0 ||
      shot.offset_x + shot.width > width() || shot.offset_y + shot.height > height())
    throw Error("simulated camera: region " + std::to_string(shot.width) + "x" +
                std::to_string(shot.height) + " at (" + std::to_string(shot.offset_x) + ", " +
                std::to_string(shot.offset_y) + ") does not fit the " + std::to_string(width()) +
                "x" + std::to_string(height()) + " sensor");
  checkView(shot.view);
  checkSettings("simulated camera", shot.exposure_us, shot.gain_db);

  std::lock_guard lock(mutex_);
  ViewRenderer& renderer = rendererOf(shot.view);
  RigSpec shaded = rig_;
  shaded.camera.exposure_us = shot.exposure_us;
  shaded.camera.gain = std::pow(10.0, shot.gain_db / 20.0);
  shaded.camera.bit_depth = shot.pixel_format == PixelFormat::Mono8 ? 8 : 12;
  if (!(renderer.rig().camera == shaded.camera)) renderer.setShading(shaded);
  const FrameImage full = shot.sequence && shot.pattern
                              ? renderer.render(*shot.sequence, *shot.pattern, shot.noise_seed)
                              : renderer.renderFlat(0.0, shot.noise_seed);
  if (shot.pixel_format == PixelFormat::Mono8) return window(std::get<Image8>(full), shot, 0);
  return window(std::get<Image16>(full), shot,
                shot.pixel_format == PixelFormat::Mono16 ? kMono16Shift : 0);
}

}  // namespace gridscan::sim
