// The in-process simulated camera and projector: frame k shows what the projector showed at
// trigger k, in every trigger mode; bad parameters and timeouts give clear answers.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>

#include "drivers/factory.h"
#include "drivers/sim/simulated_camera.h"
#include "drivers/sim/simulated_projector.h"
#include "pipeline/core/error.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/virtual_rig.h"
#include "tests/support/error_text.h"
#include "tests/support/frame_check.h"

namespace gridscan::drivers {
namespace {

using std::chrono::milliseconds;

constexpr const char* kScene = "sphere-on-plane:views=3";

class SimulatedDevices : public ::testing::Test {
 protected:
  const sim::RigSpec spec_ = sim::withSensor(sim::RigSpec{}, 160, 128);
  sim::VirtualRig rig_{spec_, sim::namedScene(kScene)};
  sim::Imager truth_{spec_, sim::namedScene(kScene)};  // the test's own, not the camera's
  SimulatedProjector projector_{"sim", rig_};
  SimulatedCamera camera_{"sim", rig_};
  const PatternSequence sequence_;

  void SetUp() override {
    projector_.load(sequence_);
    projector_.start();
  }

  sim::Shot shotFor(const CameraConfig& c, int view) const {
    return shotOf(c, {std::make_shared<const PatternSequence>(sequence_), std::nullopt, view}, 0);
  }
};

TEST_F(SimulatedDevices, OverAThousandTriggersEveryFrameShowsItsTriggersPattern) {
  const CameraConfig config = camera_.config();
  ASSERT_TRUE(testing::patternsDistinct(truth_, shotFor(config, 0)));
  camera_.start();
  const int n = sequence_.count();
  int checked = 0;
  for (int i = 0; i < 1000; ++i) {
    // A stride coprime to n, so a frame one trigger late or early shows another pattern.
    const int k = (i * 5) % n;
    const int view = (i / 100) % 3;
    if (view != projector_.view()) projector_.setView(view);
    projector_.show(k);
    camera_.trigger(k);
    // The projector moves on before the frame is grabbed, as it does in a pipelined scan.
    projector_.show((k + 1) % n);
    const auto frame = camera_.grab(milliseconds(1000));
    ASSERT_TRUE(frame) << "trigger " << i;
    ASSERT_EQ(frame->pattern_index, k) << "trigger " << i;
    ASSERT_EQ(testing::patternShown(*frame, truth_, shotFor(config, view), k), k)
        << "trigger " << i << ", frame " << frame->id;
    ++checked;
  }
  EXPECT_EQ(checked, 1000);
}

TEST_F(SimulatedDevices, TriggersQueueAndFramesComeBackInOrder) {
  CameraConfig config = camera_.config();
  config.pixel_format = PixelFormat::Mono16;
  camera_.configure(config);
  camera_.start();
  for (int k = 0; k < 8; ++k) {
    projector_.show(k);
    camera_.trigger(k);
  }
  for (int k = 0; k < 8; ++k) {
    const auto frame = camera_.grab(milliseconds(1000));
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->pixel_format, PixelFormat::Mono16);
    EXPECT_TRUE(std::holds_alternative<Image16>(frame->image));
    EXPECT_EQ(testing::patternShown(*frame, truth_, shotFor(config, 0), k), k);
  }
}

TEST_F(SimulatedDevices, HardwareTriggerFollowsTheProjectorsTriggerLine) {
  CameraConfig config = camera_.config();
  config.trigger_mode = TriggerMode::Hardware;
  config.width = 64;
  config.height = 48;
  config.offset_x = 40;
  config.offset_y = 30;
  camera_.configure(config);
  camera_.start();
  for (int i = 0; i < 100; ++i) {
    const int k = (i * 7) % sequence_.count();
    projector_.show(k);
    const auto frame = camera_.grab(milliseconds(1000));
    ASSERT_TRUE(frame) << "pulse " << i;
    EXPECT_EQ(frame->width(), 64);
    ASSERT_EQ(testing::patternShown(*frame, truth_, shotFor(config, 0), k), k) << "pulse " << i;
  }
}

TEST_F(SimulatedDevices, FreeRunImagesWhatIsShown) {
  CameraConfig config = camera_.config();
  config.trigger_mode = TriggerMode::FreeRun;
  camera_.configure(config);
  camera_.start();
  projector_.show(3);
  const auto frame = camera_.grab(milliseconds(1000));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->pattern_index, 3);
  EXPECT_EQ(testing::patternShown(*frame, truth_, shotFor(config, 0), 3), 3);
}

TEST_F(SimulatedDevices, AGrabWithoutATriggerTimesOutWithNoFrame) {
  camera_.start();
  // The timeout's contract, not a speed goal: a lower bound only (the grab waited, rather than
  // giving up at once); a slow machine can only make it pass.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(camera_.grab(milliseconds(50)));
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(50));
  CameraConfig config = camera_.config();
  camera_.stop();
  config.trigger_mode = TriggerMode::Hardware;
  camera_.configure(config);
  camera_.start();
  EXPECT_FALSE(camera_.grab(milliseconds(50)));
}

TEST_F(SimulatedDevices, BadParametersAreRefusedNamingTheDeviceAndTheField) {
  CameraConfig config = camera_.config();
  config.width = 161;
  try {
    camera_.configure(config);
    FAIL() << "a region wider than the sensor was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "sim: region 161x128 at (0, 0) does not fit the 160x128 sensor");
  }
  config = camera_.config();
  config.exposure_us = 1;
  EXPECT_THROW(camera_.configure(config), Error);
  config = camera_.config();
  config.trigger_mode = TriggerMode::Hardware;
  config.trigger_line = "Line3";
  EXPECT_THROW(camera_.configure(config), Error);
  config.trigger_line = SimulatedCamera::kTriggerLine;
  config.trigger_edge = TriggerEdge::Falling;
  EXPECT_EQ(gridscan::testing::errorOf([&] { camera_.configure(config); }),
            "sim: trigger line 'Line0' on the falling edge is not offered (the simulated "
            "projector's pulses trigger on the rising edge only)");
  EXPECT_EQ(camera_.config().width, 160) << "a refused configuration left the old one";

  EXPECT_THROW(camera_.trigger(0), Error) << "trigger while stopped";
  EXPECT_THROW(camera_.grab(milliseconds(1)), Error) << "grab while stopped";
  camera_.start();
  EXPECT_THROW(camera_.configure(camera_.config()), Error) << "configure while started";
  for (std::size_t i = 0; i < SimulatedCamera::kMaxPendingTriggers; ++i) camera_.trigger(0);
  EXPECT_THROW(camera_.trigger(0), Error) << "more triggers than buffers";

  EXPECT_THROW(projector_.show(sequence_.count()), Error);
  EXPECT_THROW(projector_.setView(3), Error) << "the scene has views 0..2";
  EXPECT_EQ(projector_.view(), 0);
  EXPECT_THROW(projector_.load(sequence_), Error) << "load while started";
  projector_.stop();
  EXPECT_FALSE(projector_.showing());
  EXPECT_THROW(projector_.show(0), Error) << "show while stopped";
}

TEST(SimulatedDevicesFactory, MakesThePairOnOneRigAndSaysWhatIsMissing) {
  sim::VirtualRig rig(sim::RigSpec{}, sim::namedScene("plane"));
  const DeviceContext context{&rig};
  const auto camera = makeCamera("sim", context);
  const auto projector = makeProjector("sim", context);
  EXPECT_EQ(camera->id(), "sim");
  EXPECT_EQ(camera->sensor().width, 1280);
  EXPECT_EQ(projector->id(), "sim");
  EXPECT_EQ(projector->patternCount(), 0);

  using gridscan::testing::errorOf;
  EXPECT_EQ(errorOf([] { makeCamera("sim"); }),
            "camera 'sim': no virtual rig to image (DeviceContext::virtual_rig is not set)");
  EXPECT_EQ(errorOf([] { makeCamera("sim:x"); }),
            "camera 'sim:x': the simulated camera takes no argument");
  EXPECT_EQ(errorOf([] { makeProjector("simcam:127.0.0.1:port"); }),
            "projector 'simcam:127.0.0.1:port': 'port' is not a port number");
  EXPECT_EQ(errorOf([] { makeProjector("simcam:localhost"); }),
            "projector 'simcam:localhost': simcam localhost:3957: not an IPv4 address and port");
  EXPECT_EQ(errorOf([] { makeProjector("simcam:"); }),
            "projector 'simcam:': needs the simcam's address");
}

}  // namespace
}  // namespace gridscan::drivers
