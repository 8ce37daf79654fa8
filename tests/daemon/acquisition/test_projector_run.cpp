// Projector-run capture on the in-process simulation: the simulated projector runs the sequence on
// the rig's thread and its trigger line (the emulated wire) fires the simulated camera. 1000 runs
// of 12 patterns at a 10 ms period pair every frame with its pattern (the camera records which
// pattern each pulse lit, so a mispairing would show); a pulse dropped on the wire is named; timing
// the projector cannot keep and a camera that is not wired are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <vector>

#include "daemon/acquisition/sequence_capture.h"
#include "drivers/factory.h"
#include "pipeline/core/error.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/virtual_rig.h"
#include "tests/support/error_text.h"

namespace gridscan::acquisition {
namespace {

using drivers::RunTiming;
using drivers::TriggerMode;
using gridscan::testing::errorOf;
using std::chrono::microseconds;
using std::chrono::milliseconds;

constexpr microseconds kPeriod{10000};

class ProjectorRun : public ::testing::Test {
 protected:
  ProjectorRun() {
    drivers::CameraConfig config = camera_->config();
    config.trigger_mode = TriggerMode::Hardware;
    camera_->configure(config);
    options_.projector_run = RunTiming{kPeriod, kPeriod};
  }

  // A small sensor keeps 12 000 renders cheap.
  sim::VirtualRig rig_{sim::withSensor(sim::RigSpec{}, 64, 48), sim::namedScene("sphere-on-plane")};
  const drivers::DeviceContext context_{&rig_};
  std::unique_ptr<drivers::Projector> projector_ = drivers::makeProjector("sim", context_);
  std::unique_ptr<drivers::Camera> camera_ = drivers::makeCamera("sim", context_);
  const PatternSequence sequence_;
  CaptureOptions options_;
};

TEST_F(ProjectorRun, AThousandRunsPairEveryFrameWithThePatternItsPulseLit) {
  ASSERT_EQ(sequence_.count(), 12);
  constexpr int kRuns = 1000;
  const std::int64_t period_ns = std::chrono::nanoseconds(kPeriod).count();
  // The host side of the timing: |h_k - h_0 - k * period| over the frames' host timestamps, how
  // far from its slot each frame reached the host (the pulses' own times are the schedule's).
  std::vector<std::int64_t> deviation_ns;
  deviation_ns.reserve(kRuns * 11);
  int frames = 0;
  const auto began = std::chrono::steady_clock::now();
  for (int run = 0; run < kRuns; ++run) {
    std::vector<FrameRecord> records;
    const FrameSet set = captureFrameSet(*projector_, *camera_, sequence_, {}, options_, &records);
    ASSERT_EQ(records.size(), 12u) << "run " << run;
    for (int k = 0; k < 12; ++k) {
      ASSERT_EQ(records[k].pattern_index, k)
          << "run " << run << ": frame paired to the wrong pattern";
      // The projector's clock ran the patterns: the host knows only when it grabbed each frame.
      EXPECT_EQ(records[k].shown_ns, 0);
      EXPECT_EQ(records[k].triggered_ns, 0);
      EXPECT_LE(records[k].host_timestamp_ns, records[k].grabbed_ns) << "run " << run;
      if (k > 0) {
        ASSERT_EQ(records[k].frame_id, records[k - 1].frame_id + 1) << "run " << run;
        ASSERT_EQ(records[k].device_timestamp_ns - records[0].device_timestamp_ns, k * period_ns)
            << "run " << run << ": pulses carry the schedule's times";
        deviation_ns.push_back(std::llabs(records[k].host_timestamp_ns -
                                          records[0].host_timestamp_ns - k * period_ns));
      }
      ++frames;
    }
    ASSERT_EQ(set.frames.size(), 12u);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  std::sort(deviation_ns.begin(), deviation_ns.end());
  const auto at = [&](double q) {
    return double(deviation_ns[std::size_t(q * double(deviation_ns.size() - 1))]) / 1e3;
  };
  std::cout << "[ proj-run ] " << kRuns << " runs, " << frames << " frames, 0 mispaired, in "
            << seconds << " s; frames reached the host off their k * period slot by (us): median "
            << at(0.5) << ", p99 " << at(0.99) << ", worst " << at(1.0) << "\n";
  EXPECT_EQ(frames, kRuns * 12);
  EXPECT_FALSE(camera_->started());
  EXPECT_FALSE(projector_->started());
}

TEST_F(ProjectorRun, APulseDroppedOnTheWireIsNamedNotShifted) {
  rig_.dropPulses({rig_.firedPulses() + 8});  // pattern 7's
  const std::string error =
      errorOf([&] { captureFrameSet(*projector_, *camera_, sequence_, {}, options_); });
  EXPECT_NE(error.find("sim: pattern 7 of 12 (phase"), std::string::npos) << error;
  EXPECT_NE(error.find("no frame for its trigger pulse: the frame after pattern 6's came "),
            std::string::npos)
      << error;
  EXPECT_NE(error.find(" periods (device timestamps; frame 8 is pattern 8 of 12"),
            std::string::npos)
      << error;
  EXPECT_FALSE(projector_->started());
  EXPECT_EQ(rig_.showing().pattern, std::nullopt) << "the aborted run went dark";

  // With the fault gone, the next run is whole.
  rig_.dropPulses({});
  std::vector<FrameRecord> records;
  captureFrameSet(*projector_, *camera_, sequence_, {}, options_, &records);
  EXPECT_EQ(records.back().pattern_index, 11);
}

// A session's runs: the camera keeps acquiring, the projector restarts before each run, and every
// frame of every view is its pulse's pattern, the frame ids running on from view to view.
TEST_F(ProjectorRun, ASessionsViewsEachPairEveryFrameWithTheCameraKeptAcquiring) {
  CaptureSession session(*projector_, *camera_, sequence_, options_);
  std::uint64_t last_id = 0;
  for (int view = 0; view < 20; ++view) {
    std::vector<FrameRecord> records;
    const FrameSet set = session.capture({}, &records);
    ASSERT_EQ(set.frames.size(), 12u) << "view " << view;
    for (int k = 0; k < 12; ++k)
      ASSERT_EQ(records[k].pattern_index, k) << "view " << view << ": frame paired wrongly";
    if (view > 0) {
      ASSERT_EQ(records.front().frame_id, last_id + 1) << "view " << view;
    }
    last_id = records.back().frame_id;
    ASSERT_TRUE(camera_->started()) << "view " << view;
  }
  // A pulse lost in one view fails that view alone; the next is whole.
  rig_.dropPulses({rig_.firedPulses() + 8});
  EXPECT_NE(errorOf([&] { session.capture(); }).find("no frame for its trigger pulse"),
            std::string::npos);
  EXPECT_FALSE(camera_->started());
  rig_.dropPulses({});
  std::vector<FrameRecord> records;
  session.capture({}, &records);
  EXPECT_EQ(records.back().pattern_index, 11);
  session.stop();
  EXPECT_FALSE(camera_->started());
  EXPECT_FALSE(projector_->started());
}

TEST_F(ProjectorRun, ADroppedLastPulseIsATimeoutNamingTheLastPattern) {
  rig_.dropPulses({rig_.firedPulses() + 12});
  options_.frame_timeout = milliseconds(300);
  const std::string error =
      errorOf([&] { captureFrameSet(*projector_, *camera_, sequence_, {}, options_); });
  EXPECT_NE(error.find("sim: pattern 11 of 12 (phase"), std::string::npos) << error;
  EXPECT_NE(error.find("no frame within 310 ms after pattern 10's (its trigger pulse was missed "
                       "or its frame lost)"),
            std::string::npos)
      << error;
}

TEST_F(ProjectorRun, TimingTheProjectorCannotKeepIsRefused) {
  options_.projector_run = RunTiming{microseconds(500), microseconds(500)};
  EXPECT_EQ(errorOf([&] { captureFrameSet(*projector_, *camera_, sequence_, {}, options_); }),
            "sim: virtual rig: run period 500 us is shorter than the 1000 us the simulated "
            "projector can keep");
  options_.projector_run = RunTiming{microseconds(2000), microseconds(1000)};
  EXPECT_EQ(errorOf([&] { captureFrameSet(*projector_, *camera_, sequence_, {}, options_); }),
            "sim: run timing: exposure 2000 us is longer than the period 1000 us");
  EXPECT_FALSE(projector_->started());
}

TEST_F(ProjectorRun, ACameraNotInHardwareTriggerModeIsRefused) {
  drivers::CameraConfig config = camera_->config();
  config.trigger_mode = TriggerMode::Software;
  camera_->configure(config);
  EXPECT_EQ(errorOf([&] { captureFrameSet(*projector_, *camera_, sequence_, {}, options_); }),
            "sim: a projector-run capture needs the camera in hardware trigger mode (the "
            "projector's trigger out fires it); it is in software trigger mode");
}

TEST_F(ProjectorRun, RunWithNoSequenceIsRefused) {
  EXPECT_EQ(errorOf([&] { projector_->start(); }),
            "sim: start before a pattern sequence was loaded");
  EXPECT_EQ(errorOf([&] { projector_->run(RunTiming{}); }), "sim: run while stopped");
  sim::VirtualRig bare(sim::withSensor(sim::RigSpec{}, 64, 48), sim::namedScene("sphere-on-plane"));
  EXPECT_EQ(errorOf([&] { bare.run(kPeriod, kPeriod, 0); }),
            "virtual rig: run before a sequence was loaded");
}

}  // namespace
}  // namespace gridscan::acquisition
