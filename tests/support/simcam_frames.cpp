#include "tests/support/simcam_frames.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>

#include "drivers/sim/simulated_camera.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "tests/support/frame_check.h"

namespace gridscan::testing {

sim::Imager truthFor(const SimcamSetup& setup) {
  const sim::RigSpec rig = sim::withSensor(sim::RigSpec{}, 160, 128);
  EXPECT_EQ(setup.sensor, "160x128");
  return sim::Imager(rig, sim::namedScene(setup.scene));
}

sim::Shot shotFor(const PatternSequence& sequence, const drivers::CameraConfig& c, int view) {
  return drivers::shotOf(c, {std::make_shared<const PatternSequence>(sequence), std::nullopt, view},
                         0);
}

int triggerAndCheck(drivers::Camera& camera, drivers::SimulatedProjector& projector,
                    const sim::Imager& truth, const PatternSequence& sequence, int count) {
  const int n = sequence.count();
  int checked = 0;
  for (int i = 0; i < count; ++i) {
    const int k = (i * 5) % n;
    const int view = (i / 100) % 3;
    if (view != projector.view()) projector.setView(view);
    projector.show(k);
    camera.trigger(k);
    const auto frame = camera.grab(std::chrono::milliseconds(5000));
    EXPECT_TRUE(frame) << "trigger " << i << ": no frame in 5 s";
    if (!frame) return checked;
    EXPECT_EQ(frame->pattern_index, k);
    const int shown = patternShown(*frame, truth, shotFor(sequence, camera.config(), view), k);
    EXPECT_EQ(shown, k) << "trigger " << i << ", frame " << frame->id;
    if (shown != k) return checked;
    ++checked;
  }
  return checked;
}

}  // namespace gridscan::testing
