// The Aravis backend against gridscan-simcam (and Aravis's own fake camera) when things go wrong:
// a lossy link, a camera killed mid-sequence, trigger settings a device lacks, a pixel format it
// lacks, and a device that is not there. Each is reported naming the device and the problem, no
// broken frame is passed on as good, and every socket and file is released (the process's open
// descriptors are counted before the camera opens and after it is destroyed).
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "drivers/factory.h"
#include "pipeline/core/error.h"
#include "tests/support/error_text.h"
#include "tests/support/frame_check.h"
#include "tests/support/open_fds.h"
#include "tests/support/simcam_frames.h"
#include "tests/support/simcam_process.h"
#include "tests/support/test_environment.h"

namespace gridscan::drivers {
namespace {

using std::chrono::milliseconds;
using testing::errorOf;
using testing::openFdCount;
using testing::SimcamProcess;
using testing::SimcamSetup;

const std::string kCamera = std::string("aravis:") + SimcamProcess::kAddress;
const std::string kProjector = std::string("simcam:") + SimcamProcess::kAddress;

// Aravis's first camera opens what it keeps for the process (glib's main context and its worker);
// opening one before counting leaves only what a camera itself holds to be counted.
void openOnceBeforeCounting() {
  makeCamera(kCamera);
}

struct LossyRun {
  int triggers = 0;
  int complete = 0;               // delivered, and byte-identical to the simulator's render
  int withheld = 0;               // FrameIncomplete
  int no_frame = 0;               // nothing within the grab timeout
  std::uint64_t lost_before = 0;  // summed over the delivered frames
  CameraStats stats;
};

LossyRun triggerOverALossyLink(const std::string& ratio, int triggers) {
  SimcamSetup setup;
  setup.extra_args = {"--gvsp-lost-ratio", ratio};
  const SimcamProcess simcam(setup);
  const sim::Imager truth = testing::truthFor(simcam.setup());
  const PatternSequence sequence;
  auto projector = makeProjector(kProjector);
  auto& simulated = dynamic_cast<SimulatedProjector&>(*projector);
  auto camera = makeCamera(kCamera);
  projector->load(sequence);
  projector->start();
  camera->start();

  LossyRun run;
  run.triggers = triggers;
  for (int i = 0; i < triggers; ++i) {
    const int k = (i * 5) % sequence.count();
    projector->show(k);
    camera->trigger(k);
    try {
      const std::optional<Frame> frame = camera->grab(milliseconds(5000));
      if (!frame) {
        ++run.no_frame;
        continue;
      }
      EXPECT_EQ(frame->pattern_index, k);
      EXPECT_EQ(
          testing::patternShown(*frame, truth,
                                testing::shotFor(sequence, camera->config(), simulated.view()), k),
          k)
          << "trigger " << i << ": frame " << frame->id << " was delivered but is not the render";
      run.lost_before += frame->lost_before;
      ++run.complete;
    } catch (const FrameIncomplete& e) {
      EXPECT_EQ(std::string(e.what()).rfind(kCamera + ": a frame ", 0), 0u) << e.what();
      EXPECT_CONTAINS(e.what(), " is incomplete: ");
      ++run.withheld;
    }
  }
  run.stats = camera->stats();
  std::cout << "[ lossy    ] gvsp-lost-ratio " << ratio << ": " << triggers << " triggers, "
            << run.stats.frames << " frames complete and identical, " << run.stats.incomplete
            << " incomplete and withheld, " << run.no_frame << " without a frame, "
            << run.stats.lost << " lost; packets missing " << run.stats.packets_missing
            << ", resent " << run.stats.packets_resent << "\n";
  return run;
}

void expectEveryTriggerAccountedFor(const LossyRun& run) {
  EXPECT_EQ(run.complete + run.withheld + run.no_frame, run.triggers);
  EXPECT_EQ(run.stats.frames, std::uint64_t(run.complete));
  EXPECT_EQ(run.stats.incomplete, std::uint64_t(run.withheld));
  EXPECT_LE(run.stats.lost, std::uint64_t(run.no_frame)) << "only a frame that never came is lost";
  EXPECT_EQ(run.lost_before, run.stats.lost) << "each lost frame is before a delivered one";
  EXPECT_GT(run.complete, 0);
  EXPECT_GT(run.withheld, 0) << "a lossy link broke no frame: is the loss applied?";
  EXPECT_GT(run.stats.packets_missing, 0u);
}

// 17 packets a frame (160x128 Mono8 at 1400-byte packets, leader and trailer): at 1 % about one
// frame in seven loses one, at 10 % most do. The fake camera does not answer resend requests.
TEST(AravisFaults, OnALinkLosingOnePercentEveryFrameIsIdenticalOrWithheld) {
  expectEveryTriggerAccountedFor(triggerOverALossyLink("0.01", 300));
}

TEST(AravisFaults, OnALinkLosingTenPercentEveryFrameIsIdenticalOrWithheld) {
  expectEveryTriggerAccountedFor(triggerOverALossyLink("0.1", 150));
}

// Free-running at the fake camera's 25 frames/s into 8 buffers, a consumer that looks away for
// 1.5 s misses frames: the device numbered them, they never came.
TEST(AravisFaults, FramesASlowConsumerMissesAreCountedAsLostBeforeTheNextOne) {
  const SimcamProcess simcam;
  auto camera = makeCamera(kCamera);
  CameraConfig config = camera->config();
  config.trigger_mode = TriggerMode::FreeRun;
  camera->configure(config);
  camera->start();
  ASSERT_TRUE(camera->grab(milliseconds(5000)));
  std::this_thread::sleep_for(milliseconds(1500));
  std::optional<Frame> previous;
  std::uint64_t lost_before = 0;
  for (int i = 0; i < 20; ++i) {
    std::optional<Frame> frame = camera->grab(milliseconds(5000));
    ASSERT_TRUE(frame) << "free-running frame " << i;
    if (previous) {
      EXPECT_EQ(frame->id, previous->id + 1 + frame->lost_before) << "frame " << frame->id;
    }
    lost_before += frame->lost_before;
    previous = std::move(frame);
  }
  const CameraStats stats = camera->stats();
  EXPECT_GT(stats.lost, 0u);
  EXPECT_EQ(lost_before, stats.lost) << "one frame had none before it: the first after start()";
  EXPECT_EQ(stats.incomplete, 0u);
  std::cout << "[ lost     ] a slow consumer: " << stats.lost << " frames lost, " << stats.frames
            << " delivered\n";
}

TEST(AravisFaults, ASimcamKilledMidSequenceIsReportedWithinTheGrabTimeout) {
  auto simcam = std::make_unique<SimcamProcess>();
  auto projector = makeProjector(kProjector);
  projector->load(PatternSequence());
  projector->start();
  openOnceBeforeCounting();
  const int fds_before = openFdCount();
  auto camera = makeCamera(kCamera);
  camera->start();
  for (int i = 0; i < 5; ++i) {
    projector->show(i);
    camera->trigger(i);
    ASSERT_TRUE(camera->grab(milliseconds(5000))) << "trigger " << i;
  }

  kill(simcam->process().pid(), SIGKILL);
  ASSERT_TRUE(simcam->process().wait(std::chrono::seconds(10)));
  // Aravis's heartbeat finds the device gone within about 6 s (a 1 s period, then 5 s of
  // retries); the grab must say so rather than wait out its timeout or hang. The bound is loose:
  // it tells "reported" from "hung", not a speed.
  const milliseconds timeout(20000);
  const auto start = std::chrono::steady_clock::now();
  const std::string error = errorOf([&] { camera->grab(timeout); });
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(error, kCamera + ": control lost: the camera stopped answering");
  EXPECT_LT(elapsed, timeout);
  std::cout << "[ lost     ] control lost reported "
            << std::chrono::duration<double>(elapsed).count() << " s after the kill\n";
  EXPECT_EQ(errorOf([&] { camera->trigger(0); }), error) << "and the camera is not asked again";
  EXPECT_EQ(errorOf([&] { camera->grab(milliseconds(10)); }), error);
  camera.reset();  // some seconds: Aravis retries its goodbyes to the vanished device
  EXPECT_EQ(openFdCount(), fds_before);
  projector.reset();
  simcam.reset();

  // The device back: the camera opens again, as any camera would.
  simcam = std::make_unique<SimcamProcess>();
  projector = makeProjector(kProjector);
  projector->load(PatternSequence());
  projector->start();
  camera = makeCamera(kCamera);
  camera->start();
  projector->show(3);
  camera->trigger(3);
  const std::optional<Frame> frame = camera->grab(milliseconds(5000));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->pattern_index, 3);
}

TEST(AravisFaults, HardwareTriggerLineAndEdgeAreCheckedThroughGenicam) {
  const SimcamProcess simcam;
  auto camera = makeCamera(kCamera);
  CameraConfig config = camera->config();
  config.trigger_mode = TriggerMode::Hardware;
  config.trigger_line = "Line1";
  EXPECT_EQ(errorOf([&] { camera->configure(config); }),
            kCamera +
                ": trigger line 'Line1' on the rising edge: the device has no line 'Line1' (its "
                "trigger sources are Line0, Software)");
  config.trigger_line = "Line0";
  config.trigger_edge = TriggerEdge::Falling;
  EXPECT_EQ(errorOf([&] { camera->configure(config); }),
            kCamera +
                ": trigger line 'Line0' on the falling edge: the device does not offer "
                "FallingEdge (its trigger activations are RisingEdge)");
  EXPECT_EQ(camera->config().trigger_mode, TriggerMode::Software) << "refused: the old one stays";

  config.trigger_edge = TriggerEdge::Rising;
  camera->configure(config);
  EXPECT_EQ(camera->config().trigger_mode, TriggerMode::Hardware);
  EXPECT_EQ(camera->config().trigger_line, "Line0");
  EXPECT_EQ(camera->config().trigger_edge, TriggerEdge::Rising);

  // Back to software trigger, the device serves frames again.
  config.trigger_mode = TriggerMode::Software;
  camera->configure(config);
  camera->start();
  camera->trigger(0);
  EXPECT_TRUE(camera->grab(milliseconds(5000)));
}

TEST(AravisFaults, BadSettingsAndTimeoutsLeaveNoDescriptorOpen) {
  const SimcamProcess simcam;
  openOnceBeforeCounting();
  const int fds_before = openFdCount();
  {
    auto camera = makeCamera(kCamera);
    CameraConfig config = camera->config();
    config.offset_x = 100;
    EXPECT_EQ(errorOf([&] { camera->configure(config); }),
              kCamera + ": region 160x128 at (100, 0) does not fit the 160x128 sensor");
    camera->start();
    EXPECT_FALSE(camera->grab(milliseconds(100))) << "no trigger, no frame";
  }
  EXPECT_EQ(openFdCount(), fds_before) << "after a refused region and a timeout";
  {
    auto camera = makeCamera(kCamera + "?packet-size=576&socket-buffer=fixed:65536");
    camera->start();
  }
  EXPECT_EQ(openFdCount(), fds_before) << "destroyed while started";
}

TEST(AravisFaults, NoDeviceOnTheAddressIsNamed) {
  const testing::AddressLock lock(SimcamProcess::kAddress);  // so no simcam of another test listens
  errorOf([] { makeCamera(kCamera); });
  const int fds_before = openFdCount();
  const std::string error = errorOf([] { makeCamera(kCamera); });
  EXPECT_EQ(error.rfind(kCamera + ": cannot open the device", 0), 0u) << error;
  EXPECT_EQ(openFdCount(), fds_before);
}

TEST(AravisFaults, PacketSizeAndSocketBufferOptionsDeliverTheSameFrames) {
  const SimcamProcess simcam;
  const sim::Imager truth = testing::truthFor(simcam.setup());
  const PatternSequence sequence;
  auto projector = makeProjector(kProjector);
  projector->load(sequence);
  projector->start();
  for (const char* options : {"?packet-size=576", "?packet-size=9000&socket-buffer=fixed:1048576",
                              "?packet-size=auto&socket-buffer=auto", "?packet-resend=never"}) {
    SCOPED_TRACE(options);
    auto camera = makeCamera(kCamera + options);
    EXPECT_EQ(camera->id(), kCamera + options);
    camera->start();
    EXPECT_EQ(testing::triggerAndCheck(*camera, dynamic_cast<SimulatedProjector&>(*projector),
                                       truth, sequence, 20),
              20);
  }
}

// Aravis's own fake camera has another GenICam description: no Mono12.
TEST(AravisFaults, APixelFormatTheDeviceLacksIsNamedWithWhatItOffers) {
  if (testing::arvFakeGvCameraExecutable().empty())
    GTEST_SKIP() << "arv-fake-gv-camera-0.8 is not installed (Debian package aravis-tools)";
  const testing::AddressLock lock(SimcamProcess::kAddress);
  testing::ChildProcess device(testing::arvFakeGvCameraExecutable(),
                               {"--interface", SimcamProcess::kAddress},
                               testing::logPath("arv-fake-gv-camera"));
  std::unique_ptr<Camera> camera;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!camera) {
    try {
      camera = makeCamera(kCamera);
    } catch (const Error& e) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << e.what() << "\n" << device.output();
      std::this_thread::sleep_for(milliseconds(100));
    }
  }
  CameraConfig config = camera->config();
  config.pixel_format = PixelFormat::Mono12;
  EXPECT_EQ(errorOf([&] { camera->configure(config); }),
            kCamera +
                ": pixel format Mono12 is not offered by the device (it offers BayerBG8, BayerGB8, "
                "BayerGR8, BayerRG8, Mono8, RGB8, Mono16)");
  EXPECT_EQ(camera->config().pixel_format, PixelFormat::Mono8);
}

TEST(AravisFaults, SimcamRefusesALostRatioOutsideZeroToOne) {
  const testing::AddressLock lock(SimcamProcess::kAddress);
  SimcamSetup setup;
  setup.extra_args = {"--gvsp-lost-ratio", "1.5"};
  testing::ChildProcess simcam(testing::simcamExecutable(), testing::simcamArguments(setup),
                               testing::logPath("simcam"));
  const auto status = simcam.wait(std::chrono::seconds(60));
  ASSERT_TRUE(status);
  EXPECT_EQ(*status, 1);
  EXPECT_CONTAINS(simcam.output(), "gridscan-simcam: GVSP lost ratio 1.5 is outside 0 .. 1\n");
}

}  // namespace
}  // namespace gridscan::drivers
