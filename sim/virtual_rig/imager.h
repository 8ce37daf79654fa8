// Imager: a simulated camera's sensor. It turns a Shot into the image a camera would deliver,
// through one ViewRenderer per view: ray-cast once, re-shaded when exposure, gain or bit depth
// change. Mono8 renders an 8-bit sensor; Mono12 a 12-bit one; Mono16 the same 12-bit sensor with
// its values in the top bits of the word (times 16), as 12-bit sensors that offer Mono16 deliver
// them.
#pragma once

#include <map>
#include <mutex>
#include <string_view>

#include "pipeline/core/grid.h"
#include "sim/rig_spec.h"
#include "sim/scene/scene.h"
#include "sim/view_renderer.h"
#include "sim/virtual_rig/shot.h"

namespace gridscan::sim {

class Imager {
 public:
  // The limits a simulated camera accepts, the same in-process and over GigE Vision (they are the
  // Aravis fake camera's).
  static constexpr double kMinExposureUs = 10;
  static constexpr double kMaxExposureUs = 1e7;
  static constexpr double kMaxGainDb = 10;
  // Throws gridscan::Error "<who>: exposure ... is outside 10 .. 10000000 us", or the same for
  // the gain, when a setting is beyond those limits.
  static void checkSettings(std::string_view who, double exposure_us, double gain_db);

  // Validates the rig (gridscan::Error) and keeps copies of both.
  Imager(const RigSpec& rig, Scene scene);
  Imager(const Imager&) = delete;
  Imager& operator=(const Imager&) = delete;

  // The full sensor, pixels.
  int width() const { return rig_.camera.intrinsics.width; }
  int height() const { return rig_.camera.intrinsics.height; }
  int viewCount() const { return int(scene_.views.size()); }
  const RigSpec& rig() const { return rig_; }
  const Scene& scene() const { return scene_; }

  // Ray-casts `view` now unless it was, so that no frame waits for it (gridscan::Error for a view
  // the scene lacks). render() casts a view not prepared on first use.
  void prepare(int view) const;

  // Throws gridscan::Error naming the field when the shot's region, view, pattern, exposure or gain
  // is out of range. Safe from several threads; renders one at a time.
  FrameImage render(const Shot& shot) const;

  // The view's renderer, cast on first use: its truth, and renders outside a camera's path (the
  // flat frames of a calibration). Its shading is that of the last shot rendered, so do not use it
  // while another thread renders shots.
  const ViewRenderer& viewRenderer(int view) const;

 private:
  void checkView(int view) const;
  // Under mutex_: the view's renderer, cast if it was not.
  ViewRenderer& rendererOf(int view) const;

  RigSpec rig_;
  Scene scene_;
  mutable std::mutex mutex_;
  mutable std::map<int, ViewRenderer> renderers_;  // by view
};

}  // namespace gridscan::sim
