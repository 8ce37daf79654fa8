// The V4L2 backend on a device that crops, inside the VM: vivid's HDMI input. A region with an
// offset is that part of the sensor, pixel for pixel.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <set>
#include <string>

#include "drivers/factory.h"
#include "tests/drivers/v4l2/vm/vivid.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers {
namespace {

namespace vivid = gridscan::testing::vivid;
using std::chrono::milliseconds;

Frame grabOne(Camera& camera) {
  camera.start();
  std::optional<Frame> frame = camera.grab(milliseconds(2000));
  camera.stop();
  if (!frame) throw Error("no frame within 2 s");
  return std::move(*frame);
}

TEST(VividCrop, ARegionWithAnOffsetIsThatPartOfTheSensor) {
  vivid::setInput(3);
  vivid::setControl(vivid::kOsdTextMode, 2);  // no text: the frames show the pattern alone
  {
    std::unique_ptr<Camera> camera = makeCamera("v4l2:/dev/video0");
    const SensorSize sensor = camera->sensor();
    EXPECT_CONTAINS(
        vivid::v4l2Ctl("--get-selection target=crop_bounds"),
        "Width " + std::to_string(sensor.width) + ", Height " + std::to_string(sensor.height));
    CameraConfig config = camera->config();
    config.trigger_mode = TriggerMode::FreeRun;
    camera->configure(config);
    const Frame full = grabOne(*camera);

    config.offset_x = 16;
    config.offset_y = 8;
    config.width = 320;
    config.height = 240;
    camera->configure(config);
    EXPECT_EQ(camera->config(), config);
    EXPECT_CONTAINS(vivid::v4l2Ctl("--get-selection target=crop"),
                    "Left 16, Top 8, Width 320, Height 240");
    const Frame part = grabOne(*camera);
    ASSERT_EQ(part.width(), 320);
    ASSERT_EQ(part.height(), 240);
    const auto& p = std::get<Image8>(part.image);
    const auto& f = std::get<Image8>(full.image);
    int differing = 0;
    std::set<int> values;
    for (int v = 0; v < 240; ++v)
      for (int u = 0; u < 320; ++u) {
        differing += p(u, v) != f(u + 16, v + 8);
        values.insert(p(u, v));
      }
    EXPECT_EQ(differing, 0);
    EXPECT_GE(values.size(), 2u);  // it spans bars of the pattern, so the comparison can fail
  }
  vivid::setControl(vivid::kOsdTextMode, 0);
  vivid::setInput(0);
}

}  // namespace
}  // namespace gridscan::drivers
