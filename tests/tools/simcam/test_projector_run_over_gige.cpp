// Projector-run capture through gridscan-simcam over GigE Vision: the simcam runs the sequence on
// its own clock and its emulated trigger wire fires its camera (the Aravis fake camera, in
// hardware trigger mode on Line0), while the host only grabs through the Aravis backend. The
// frames are the simulator's renders byte for byte, a pulse dropped on the wire (--drop-pulse) is
// named, and a period the simcam's camera cannot follow is refused.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "daemon/acquisition/sequence_capture.h"
#include "drivers/factory.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "tests/support/error_text.h"
#include "tests/support/same_bits.h"
#include "tests/support/simcam_process.h"

namespace gridscan::acquisition {
namespace {

using drivers::RunTiming;
using gridscan::testing::errorOf;
using gridscan::testing::sameBits;
using gridscan::testing::SimcamProcess;
using gridscan::testing::SimcamSetup;
using std::chrono::microseconds;

constexpr microseconds kPeriod{10000};

// The simcam's projector and its camera, wired: hardware trigger on Line0 at the rig's exposure.
struct WiredDevices {
  explicit WiredDevices(const sim::RigSpec& rig) {
    drivers::CameraConfig config = camera->config();
    config.exposure_us = rig.camera.exposure_us;
    config.gain = 0;
    config.trigger_mode = drivers::TriggerMode::Hardware;
    config.trigger_line = "Line0";
    camera->configure(config);
    options.projector_run = RunTiming{kPeriod, kPeriod};
  }
  std::unique_ptr<drivers::Projector> projector =
      drivers::makeProjector(std::string("simcam:") + SimcamProcess::kAddress);
  std::unique_ptr<drivers::Camera> camera =
      drivers::makeCamera(std::string("aravis:") + SimcamProcess::kAddress);
  CaptureOptions options;
};

TEST(ProjectorRunOverGige, FramesFiredByTheWireAreTheSimulatorsRenders) {
  const SimcamProcess simcam;
  const sim::RigSpec rig = sim::withSensor(sim::RigSpec{}, 160, 128);
  WiredDevices devices(rig);
  const PatternSequence sequence;
  const sim::ViewRenderer renderer(rig, sim::namedScene(simcam.setup().scene), 0);
  for (int run = 0; run < 3; ++run) {
    std::vector<FrameRecord> records;
    const FrameSet captured = captureFrameSet(*devices.projector, *devices.camera, sequence, {},
                                              devices.options, &records);
    ASSERT_EQ(captured.frames.size(), std::size_t(sequence.count()));
    for (int k = 0; k < sequence.count(); ++k) {
      EXPECT_NE(records[k].device_timestamp_ns, 0) << "the wire stamps the exposure's start";
      EXPECT_TRUE(sameBits(captured.frames[k], renderer.render(sequence, k, records[k].frame_id)))
          << "run " << run << ", pattern " << k << ", frame " << records[k].frame_id;
    }
  }
  EXPECT_FALSE(devices.camera->started());
  EXPECT_FALSE(devices.projector->started());
}

TEST(ProjectorRunOverGige, APulseDroppedOnTheWireIsNamed) {
  SimcamSetup setup;
  setup.extra_args = {"--drop-pulse", "8"};  // the simcam's 8th pulse: pattern 7 of the first run
  const SimcamProcess simcam(setup);
  WiredDevices devices(sim::withSensor(sim::RigSpec{}, 160, 128));
  const PatternSequence sequence;
  const std::string error = errorOf(
      [&] { captureFrameSet(*devices.projector, *devices.camera, sequence, {}, devices.options); });
  EXPECT_CONTAINS(error, "aravis:127.0.0.1: pattern 7 of 12 (phase");
  EXPECT_CONTAINS(error, "no frame for its trigger pulse: the frame after pattern 6's came ");
  EXPECT_CONTAINS(error, " periods (device timestamps; frame ");
  EXPECT_CONTAINS(error, " is pattern 8 of 12 (");
  for (int run = 0; run < 2; ++run) {
    std::vector<FrameRecord> records;
    captureFrameSet(*devices.projector, *devices.camera, sequence, {}, devices.options, &records);
    EXPECT_EQ(records.size(), std::size_t(sequence.count())) << "the later runs are whole";
  }
}

TEST(ProjectorRunOverGige, APeriodTheSimcamsCameraCannotFollowIsRefused) {
  SimcamSetup setup;
  setup.trigger_rate = "1000";  // it looks for a trigger each millisecond: 2 ms at the least
  const SimcamProcess simcam(setup);
  WiredDevices devices(sim::withSensor(sim::RigSpec{}, 160, 128));
  devices.options.projector_run = RunTiming{microseconds(1500), microseconds(1500)};
  EXPECT_EQ(errorOf([&] {
              captureFrameSet(*devices.projector, *devices.camera, PatternSequence(), {},
                              devices.options);
            }),
            "simcam:127.0.0.1: simcam 127.0.0.1:3957: virtual rig: run period 1500 us is shorter "
            "than the 2000 us the simulated projector can keep");
  EXPECT_FALSE(devices.projector->started());
}

}  // namespace
}  // namespace gridscan::acquisition
