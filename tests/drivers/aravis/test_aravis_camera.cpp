// The Aravis backend on its own: a device that does not answer is named. Against a real GigE
// Vision device on loopback, gridscan-simcam, it is tested in tests/tools/simcam.
#include <gtest/gtest.h>

#include <algorithm>

#include "drivers/factory.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers {
namespace {

TEST(AravisCamera, IsBuiltIn) {
  const std::vector<std::string> backends = cameraBackends();
  EXPECT_NE(std::find(backends.begin(), backends.end(), "aravis"), backends.end());
}

TEST(AravisCamera, ADeviceThatIsNotThereIsNamed) {
  const std::string error =
      gridscan::testing::errorOf([] { makeCamera("aravis:gridscan-nosuch-camera"); });
  EXPECT_EQ(error.rfind("aravis:gridscan-nosuch-camera: cannot open the device", 0), 0u) << error;
}

}  // namespace
}  // namespace gridscan::drivers
