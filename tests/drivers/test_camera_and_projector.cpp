// The device interfaces' own rules, which hold for every backend: configure only while stopped,
// trigger and grab only while started, a frame that is not what the camera was set to is refused,
// a projector shows only a loaded sequence's patterns. Checked once here on a backend written for
// the test, which needs no device and can deliver the frames a broken device would; the backends'
// own tests check the same rules against their devices.
#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <vector>

#include "drivers/camera.h"
#include "drivers/projector.h"
#include "pipeline/core/error.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers {
namespace {

using gridscan::testing::errorOf;
using std::chrono::milliseconds;

// Frames are queued by the test; each call is counted, to show what the base class let through.
class ScriptedCamera final : public Camera {
 public:
  ScriptedCamera() : Camera("scripted") {
    CameraConfig initial;
    initial.width = 8;
    initial.height = 4;
    init({16, 12}, initial);
  }

  std::vector<Frame> frames;  // delivered in order, one a grab
  std::size_t delivered = 0;
  int configures = 0, starts = 0, stops = 0, triggers = 0, grabs = 0;

 private:
  CameraConfig doConfigure(const CameraConfig& c) override {
    ++configures;
    return c;
  }
  void doStart() override { ++starts; }
  void doStop() override { ++stops; }
  void doTrigger(int) override { ++triggers; }
  std::optional<Frame> doGrab(milliseconds) override {
    ++grabs;
    if (delivered == frames.size()) return std::nullopt;
    return frames[delivered++];
  }
};

class ScriptedProjector final : public Projector {
 public:
  explicit ScriptedProjector(ProjectorModes modes = {.host_stepped = true})
      : Projector("scripted", modes) {}
  int loads = 0, shows = 0, darks = 0, runs = 0;

 private:
  void doLoad(const PatternSequence&) override { ++loads; }
  void doStart() override { ++darks; }
  void doStop() override { ++darks; }
  void doShow(int) override { ++shows; }
  void doRun(const RunTiming&) override { ++runs; }
};

Frame frameOf(int width, int height, PixelFormat format) {
  Frame f;
  f.id = 7;
  f.pixel_format = format;
  if (format == PixelFormat::Mono8)
    f.image = Image8(width, height, 0);
  else
    f.image = Image16(width, height, 0);
  return f;
}

TEST(Camera, StateRulesAreCheckedBeforeTheBackendIsAsked) {
  ScriptedCamera camera;
  EXPECT_EQ(camera.configures, 1) << "the initial configuration";
  EXPECT_EQ(errorOf([&] { camera.trigger(0); }), "scripted: trigger while stopped");
  EXPECT_EQ(errorOf([&] { camera.grab(milliseconds(1)); }), "scripted: grab while stopped");
  camera.start();
  camera.start();
  EXPECT_EQ(camera.starts, 1) << "start() when started is a no-op";
  EXPECT_EQ(errorOf([&] { camera.configure(camera.config()); }),
            "scripted: configure while started (stop first)");
  camera.stop();
  camera.stop();
  EXPECT_EQ(camera.stops, 1) << "stop() when stopped is a no-op";

  CameraConfig hardware = camera.config();
  hardware.trigger_mode = TriggerMode::Hardware;
  camera.configure(hardware);
  camera.start();
  EXPECT_EQ(errorOf([&] { camera.trigger(0); }),
            "scripted: trigger() needs software trigger mode (configured: hardware)");
  EXPECT_EQ(camera.triggers, 0);
  EXPECT_EQ(camera.configures, 2);
}

TEST(Camera, AConfigurationOutsideTheSensorIsRefusedAndTheOldOneStays) {
  ScriptedCamera camera;
  const CameraConfig before = camera.config();
  CameraConfig c = before;
  c.offset_x = 10;
  EXPECT_EQ(errorOf([&] { camera.configure(c); }),
            "scripted: region 8x4 at (10, 0) does not fit the 16x12 sensor");
  c = before;
  c.exposure_us = 0;
  EXPECT_EQ(errorOf([&] { camera.configure(c); }), "scripted: exposure 0 us is not positive");
  c = before;
  c.trigger_mode = TriggerMode::Hardware;
  c.trigger_line.clear();
  EXPECT_EQ(errorOf([&] { camera.configure(c); }),
            "scripted: hardware trigger mode needs a trigger line");
  EXPECT_EQ(camera.config(), before);
  EXPECT_EQ(camera.configures, 1) << "nothing reached the backend";
}

TEST(Camera, AFrameThatIsNotWhatTheCameraWasSetToIsRefused) {
  ScriptedCamera camera;
  camera.start();
  camera.frames.push_back(frameOf(8, 4, PixelFormat::Mono8));
  camera.frames.push_back(frameOf(8, 5, PixelFormat::Mono8));
  camera.frames.push_back(frameOf(8, 4, PixelFormat::Mono16));
  Frame lying = frameOf(8, 4, PixelFormat::Mono8);
  lying.image = Image16(8, 4, 0);
  camera.frames.push_back(std::move(lying));
  EXPECT_TRUE(camera.grab(milliseconds(1)));
  EXPECT_EQ(errorOf([&] { camera.grab(milliseconds(1)); }),
            "scripted: frame 7 is 8x5 Mono8, but the camera is set to 8x4 Mono8");
  EXPECT_EQ(errorOf([&] { camera.grab(milliseconds(1)); }),
            "scripted: frame 7 is 8x4 Mono16, but the camera is set to 8x4 Mono8");
  EXPECT_EQ(errorOf([&] { camera.grab(milliseconds(1)); }),
            "scripted: frame 7 holds 16-bit samples for Mono8");
  EXPECT_FALSE(camera.grab(milliseconds(1))) << "no frame is an answer, not an error";
  EXPECT_TRUE(camera.started()) << "a broken frame leaves the camera started";
}

TEST(Projector, StateRulesAreCheckedBeforeTheBackendIsAsked) {
  ScriptedProjector projector;
  const PatternSequence sequence;
  EXPECT_EQ(errorOf([&] { projector.start(); }),
            "scripted: start before a pattern sequence was loaded");
  EXPECT_EQ(errorOf([&] { projector.show(0); }), "scripted: show while stopped");
  projector.load(sequence);
  EXPECT_EQ(projector.patternCount(), sequence.count());
  projector.start();
  EXPECT_EQ(errorOf([&] { projector.load(sequence); }),
            "scripted: load while started (stop first)");
  EXPECT_EQ(errorOf([&] { projector.show(sequence.count()); }),
            "scripted: pattern 12 is outside 0..11 of the loaded sequence");
  EXPECT_EQ(errorOf([&] { projector.show(-1); }),
            "scripted: pattern -1 is outside 0..11 of the loaded sequence");
  projector.show(3);
  EXPECT_EQ(projector.showing(), 3);
  projector.stop();
  EXPECT_FALSE(projector.showing());
  EXPECT_EQ(projector.loads, 1);
  EXPECT_EQ(projector.shows, 1) << "only the valid show reached the backend";
}

TEST(Projector, EachModeIsOnlyAskedOfAProjectorThatHasIt) {
  const PatternSequence sequence;
  ScriptedProjector stepped;
  stepped.load(sequence);
  stepped.start();
  EXPECT_EQ(errorOf([&] { stepped.run({}); }),
            "scripted: the projector cannot run a sequence on its own; step it with show()");

  ScriptedProjector runs({.projector_run = true});
  runs.load(sequence);
  EXPECT_EQ(errorOf([&] { runs.run({}); }), "scripted: run while stopped");
  runs.start();
  EXPECT_EQ(errorOf([&] { runs.show(0); }),
            "scripted: the projector cannot be stepped by the host; it runs sequences (run())");
  using std::chrono::microseconds;
  EXPECT_EQ(errorOf([&] {
              runs.run({microseconds(0), microseconds(10000)});
            }),
            "scripted: run timing: exposure 0 us and period 10000 us must both be positive");
  EXPECT_EQ(errorOf([&] {
              runs.run({microseconds(12000), microseconds(10000)});
            }),
            "scripted: run timing: exposure 12000 us is longer than the period 10000 us");
  runs.run({microseconds(8000), microseconds(10000)});
  EXPECT_FALSE(runs.showing()) << "the host does not know what a running projector shows";
  EXPECT_EQ(runs.runs, 1) << "only the valid run reached the backend";
  EXPECT_EQ(stepped.runs + runs.shows, 0);
}

}  // namespace
}  // namespace gridscan::drivers
