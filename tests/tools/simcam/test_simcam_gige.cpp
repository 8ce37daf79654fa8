// gridscan-simcam over real GVCP/GVSP on loopback, driven by our Aravis backend and the simcam
// projector: frame k shows what the projector showed at trigger k, and bad parameters, a taken
// address and timeouts give clear answers.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <iostream>
#include <memory>

#include "drivers/factory.h"
#include "drivers/sim/simulated_projector.h"
#include "pipeline/core/error.h"
#include "sim/virtual_rig/imager.h"
#include "tests/support/error_text.h"
#include "tests/support/frame_check.h"
#include "tests/support/simcam_frames.h"
#include "tests/support/simcam_process.h"
#include "tests/support/test_environment.h"

namespace gridscan::drivers {
namespace {

using std::chrono::milliseconds;
using testing::errorOf;
using testing::shotFor;
using testing::SimcamProcess;
using testing::SimcamSetup;
using testing::triggerAndCheck;
using testing::truthFor;

const std::string kCamera = std::string("aravis:") + SimcamProcess::kAddress;
const std::string kProjector = std::string("simcam:") + SimcamProcess::kAddress;

TEST(SimcamGige, OverAThousandTriggersEveryFrameShowsItsTriggersPattern) {
  const SimcamProcess simcam;
  const sim::Imager truth = truthFor(simcam.setup());
  const PatternSequence sequence;
  auto projector = makeProjector(kProjector);
  auto camera = makeCamera(kCamera);
  ASSERT_EQ(camera->sensor().width, 160);
  ASSERT_EQ(camera->config().pixel_format, PixelFormat::Mono8);
  ASSERT_TRUE(testing::patternsDistinct(truth, shotFor(sequence, camera->config(), 0)));
  projector->load(sequence);
  projector->start();
  camera->start();

  const auto start = std::chrono::steady_clock::now();
  const int checked = triggerAndCheck(*camera, dynamic_cast<SimulatedProjector&>(*projector), truth,
                                      sequence, 1000);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(checked, 1000);
  std::cout << "[ frames   ] " << checked << " Mono8 frames over GigE Vision checked in " << seconds
            << " s (" << 1000 * seconds / std::max(checked, 1) << " ms per trigger)\n";
  RecordProperty("frames_checked", checked);
}

TEST(SimcamGige, Mono16WithRegionExposureAndGainIsHonoured) {
  const SimcamProcess simcam;
  const sim::Imager truth = truthFor(simcam.setup());
  const PatternSequence sequence;
  auto projector = makeProjector(kProjector);
  auto camera = makeCamera(kCamera);
  CameraConfig config = camera->config();
  config.pixel_format = PixelFormat::Mono16;
  config.offset_x = 16;
  config.offset_y = 8;
  config.width = 128;
  config.height = 96;
  config.exposure_us = 4000;
  config.gain = 3;
  camera->configure(config);
  EXPECT_EQ(camera->config(), config);
  projector->load(sequence);
  projector->start();
  camera->start();
  const int checked =
      triggerAndCheck(*camera, dynamic_cast<SimulatedProjector&>(*projector), truth, sequence, 200);
  EXPECT_EQ(checked, 200);
  std::cout << "[ frames   ] " << checked << " Mono16 frames over GigE Vision checked\n";
}

TEST(SimcamGige, OpensByTheNameAravisListsItUnder) {
  const SimcamProcess simcam;
  const sim::Imager truth = truthFor(simcam.setup());
  const PatternSequence sequence;
  auto projector = makeProjector(kProjector);
  auto camera = makeCamera("aravis:" + simcam.deviceId());
  EXPECT_EQ(camera->id(), "aravis:gridscan-simcam-TEST01");
  projector->load(sequence);
  projector->start();
  camera->start();
  EXPECT_EQ(
      triggerAndCheck(*camera, dynamic_cast<SimulatedProjector&>(*projector), truth, sequence, 20),
      20);
}

TEST(SimcamGige, BadParametersGiveClearErrors) {
  const SimcamProcess simcam;
  auto camera = makeCamera(kCamera);
  CameraConfig config = camera->config();
  config.width = 200;
  EXPECT_EQ(errorOf([&] { camera->configure(config); }),
            kCamera + ": region 200x128 at (0, 0) does not fit the 160x128 sensor");
  config = camera->config();
  config.exposure_us = 5;
  EXPECT_EQ(errorOf([&] { camera->configure(config); }).rfind(kCamera + ": exposure 5.0", 0), 0u);
  EXPECT_EQ(camera->config().width, 160) << "a refused configuration left the old one";

  auto projector = makeProjector(kProjector);
  projector->load(PatternSequence());
  projector->start();
  EXPECT_EQ(errorOf([&] { dynamic_cast<SimulatedProjector&>(*projector).setView(5); }),
            kProjector + ": simcam 127.0.0.1:3957: virtual rig: view 5 is outside 0..2");
}

TEST(SimcamGige, AGrabWithoutATriggerTimesOutWithNoFrame) {
  const SimcamProcess simcam;
  auto camera = makeCamera(kCamera);
  camera->start();
  // The timeout's contract, not a speed goal: a lower bound only (the grab waited, rather than
  // giving up at once); a slow machine can only make it pass.
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(camera->grab(milliseconds(200)));
  EXPECT_GE(std::chrono::steady_clock::now() - start, milliseconds(200));
  camera->trigger(0);
  EXPECT_TRUE(camera->grab(milliseconds(5000))) << "the camera still works after a timeout";
}

TEST(SimcamGige, ASecondSimcamOnATakenAddressExitsSayingSo) {
  SimcamProcess simcam;
  SimcamSetup second = simcam.setup();
  second.serial = "TEST02";
  testing::ChildProcess other(testing::simcamExecutable(), testing::simcamArguments(second),
                              testing::logPath("second-simcam"));
  const auto status = other.wait(std::chrono::seconds(60));
  ASSERT_TRUE(status) << "the second simcam is still running";
  EXPECT_EQ(*status, 1);
  EXPECT_NE(other.output().find("gridscan-simcam: 127.0.0.1:3956 (GVCP) is in use"),
            std::string::npos)
      << other.output();
  EXPECT_TRUE(simcam.process().running()) << "the first simcam is unharmed";
}

TEST(SimcamGige, StopsCleanlyOnSigint) {
  SimcamProcess simcam;
  kill(simcam.process().pid(), SIGINT);
  const auto status = simcam.process().wait(std::chrono::seconds(30));
  ASSERT_TRUE(status);
  EXPECT_EQ(*status, 0) << simcam.process().output();
  EXPECT_NE(simcam.process().output().find("Interrupt, stopping after"), std::string::npos)
      << simcam.process().output();
}

TEST(SimcamGige, AProjectorWithNoSimcamSaysSo) {
  const testing::AddressLock lock(SimcamProcess::kAddress);  // so no simcam of another test listens
  auto projector = makeProjector(kProjector);
  EXPECT_EQ(errorOf([&] { projector->load(PatternSequence()); }),
            kProjector +
                ": simcam 127.0.0.1:3957: nothing listens there (is gridscan-simcam "
                "running?)");
}

}  // namespace
}  // namespace gridscan::drivers
