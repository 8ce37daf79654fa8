// The V4L2 backend when vivid goes away mid-stream, inside the VM: the next grab says so within
// its timeout, and the device is usable again once it is back.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>

#include "drivers/factory.h"
#include "tests/drivers/v4l2/vm/vivid.h"
#include "tests/support/error_text.h"
#include "tests/support/open_fds.h"

namespace gridscan::drivers {
namespace {

namespace vivid = gridscan::testing::vivid;
using std::chrono::milliseconds;

TEST(VividUnplug, TheNextGrabNamesTheRemovedDeviceWithinItsTimeout) {
  const int fds = gridscan::testing::openFdCount();
  {
    std::unique_ptr<Camera> camera = makeCamera("v4l2:/dev/video0");
    CameraConfig config = camera->config();
    config.width = 640;
    config.height = 360;
    config.trigger_mode = TriggerMode::FreeRun;
    camera->configure(config);
    camera->start();
    ASSERT_TRUE(camera->grab(milliseconds(2000)));
    vivid::unbindVivid();
    // A grab that hung would end the VM by its timeout instead.
    const std::string error = gridscan::testing::errorOf([&] {
      for (int i = 0; i < 8; ++i) camera->grab(milliseconds(1000));  // buffers filled before
    });
    EXPECT_CONTAINS(error, "v4l2:/dev/video0: ");
    EXPECT_CONTAINS(error, "the device was removed");
    EXPECT_TRUE(camera->started());
  }
  EXPECT_EQ(gridscan::testing::openFdCount(), fds);

  ASSERT_TRUE(vivid::bindVivid()) << "/dev/video0 did not come back";
  std::unique_ptr<Camera> camera = makeCamera("v4l2:/dev/video0");
  camera->start();
  camera->trigger(0);
  EXPECT_TRUE(camera->grab(milliseconds(5000)));
}

}  // namespace
}  // namespace gridscan::drivers
