// Aravis's own client, arv-camera-test-0.8, which we did not write, acquires frames from
// gridscan-simcam, free-running and software-triggered.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "tests/support/child_process.h"
#include "tests/support/simcam_process.h"
#include "tests/support/test_environment.h"

namespace gridscan::drivers {
namespace {

using testing::ChildProcess;
using testing::SimcamProcess;

// Runs arv-camera-test-0.8 on the device `name` for `seconds`, killed if it takes 30 s longer, and
// returns its n_completed_buffers.
int completedBuffers(const std::string& name, const std::vector<std::string>& options,
                     int seconds) {
  std::vector<std::string> args{"--name", name, "--duration", std::to_string(seconds)};
  args.insert(args.end(), options.begin(), options.end());
  ChildProcess client(testing::arvCameraTestExecutable(), args,
                      testing::logPath("arv-camera-test"));
  const auto status = client.wait(std::chrono::seconds(seconds + 30));
  EXPECT_TRUE(status) << "arv-camera-test-0.8 hung; its output:\n" << client.output();
  EXPECT_EQ(status.value_or(-1), 0) << client.output();
  const std::string output = client.output();
  EXPECT_NE(output.find("vendor name            = gridscan"), std::string::npos) << output;
  EXPECT_NE(output.find("model name             = simcam"), std::string::npos) << output;
  const std::string key = "n_completed_buffers    = ";
  const std::size_t at = output.find(key);
  if (at == std::string::npos) {
    ADD_FAILURE() << "no n_completed_buffers in:\n" << output;
    return 0;
  }
  return std::atoi(output.c_str() + at + key.size());
}

class ArvCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (testing::arvCameraTestExecutable().empty())
      GTEST_SKIP() << "arv-camera-test-0.8 is not installed (Debian package aravis-tools)";
  }
};

TEST_F(ArvCameraTest, AcquiresFreeRunningFrames) {
  const SimcamProcess simcam;
  // The fake camera streams at 25 frames/s by default; over 2 s a working link gets most of them.
  EXPECT_GE(completedBuffers(SimcamProcess::kAddress, {}, 2), 20);
}

TEST_F(ArvCameraTest, AcquiresSoftwareTriggeredFrames) {
  const SimcamProcess simcam;
  EXPECT_GE(completedBuffers(SimcamProcess::kAddress, {"--software-trigger", "20"}, 2), 20);
}

TEST_F(ArvCameraTest, FindsTheDeviceByItsName) {
  const SimcamProcess simcam;
  // By name, discovery may be answered through another interface than lo, and Aravis then puts
  // its packet socket where the loopback frames never pass (our backend checks for that case).
  EXPECT_GE(completedBuffers(simcam.deviceId(), {"--no-packet-socket"}, 2), 20);
}

}  // namespace
}  // namespace gridscan::drivers
