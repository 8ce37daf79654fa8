// SimImager: the simulated camera's sensor. It turns a SimShot into the image a camera would
// deliver, through sim::ViewRenderer: one renderer per view, ray-cast once, re-shaded when
// exposure, gain or bit depth change. Mono8 renders an 8-bit sensor; Mono12 a 12-bit one; Mono16
// the same 12-bit sensor with its values in the top bits of the word (times 16), as 12-bit
// sensors that offer Mono16 deliver them.
#pragma once

#include <map>
#include <mutex>

#include "drivers/camera.h"
#include "drivers/frame.h"
#include "drivers/sim/sim_shot.h"
#include "sim/rig.h"
#include "sim/scene/scene.h"
#include "sim/view_renderer.h"

namespace gridscan::drivers {

class SimImager {
 public:
  // The limits a simulated camera accepts, the same in-process and over GigE Vision (they are the
  // Aravis fake camera's).
  static constexpr double kMinExposureUs = 10;
  static constexpr double kMaxExposureUs = 1e7;
  static constexpr double kMaxGainDb = 10;

  // Validates the rig (gridscan::Error) and keeps copies of both.
  SimImager(const sim::Rig& rig, sim::Scene scene);
  SimImager(const SimImager&) = delete;
  SimImager& operator=(const SimImager&) = delete;

  SensorSize sensor() const;
  int viewCount() const { return int(scene_.views.size()); }

  // Ray-casts `view` now unless it was, so that no frame waits for it (gridscan::Error for a view
  // the scene lacks). render() casts a view not prepared on first use.
  void prepare(int view) const;

  // Throws gridscan::Error naming the field when the shot's region, view, pattern, exposure or gain
  // is out of range. Safe from several threads; renders one at a time.
  FrameImage render(const SimShot& shot) const;

 private:
  void checkView(int view) const;
  // Under mutex_: the view's renderer, shaded for the shot's exposure, gain and bit depth.
  const sim::ViewRenderer& rendererFor(const SimShot& shot) const;

  sim::Rig rig_;
  sim::Scene scene_;
  mutable std::mutex mutex_;
  mutable std::map<int, sim::ViewRenderer> renderers_;  // by view
};

}  // namespace gridscan::drivers
