// The V4L2 backend on vivid, inside the VM: what it reports of the device (formats, sensor,
// controls) against v4l2-ctl's view, the gain set and read back, and bad input, each named, with
// no file descriptor left open.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <algorithm>
#include <memory>
#include <regex>
#include <set>
#include <string>

#include "drivers/camera/v4l2/formats.h"
#include "drivers/camera/v4l2/v4l2_camera.h"
#include "drivers/factory.h"
#include "tests/drivers/v4l2/vm/vivid.h"
#include "tests/support/error_text.h"
#include "tests/support/open_fds.h"

namespace gridscan::drivers {
namespace {

namespace vivid = gridscan::testing::vivid;
using gridscan::testing::errorOf;

// The value of `field` ("min", "max", "value") of control `name` in v4l2-ctl --list-ctrls; -1 when
// it is not listed.
long ctrlField(const std::string& list, const std::string& name, const std::string& field) {
  std::smatch m;
  const std::regex line("\\b" + name + " 0x[0-9a-f]+ \\([a-z]+\\)[^\\n]*\\b" + field +
                        "=(-?[0-9]+)");
  return std::regex_search(list, m, line) ? std::stol(m[1]) : -1;
}

TEST(VividDevices, TheListingIsWhatV4l2CtlSees) {
  const std::string info = vivid::v4l2Ctl("--info");
  const std::string formats = vivid::v4l2Ctl("--list-formats-ext");
  // Deliverable formats and the largest discrete size among their sections.
  std::set<std::string> expected_formats;
  SensorSize expected_sensor;
  bool deliverable = false;
  std::smatch m;
  for (auto it = formats.cbegin(); std::regex_search(
           it, formats.cend(), m, std::regex("\\[\\d+\\]: '([^']+)'|Discrete (\\d+)x(\\d+)"));
       it = m.suffix().first) {
    if (m[1].matched) {
      const auto fourcc = v4l2::parseFourcc(m[1].str());
      deliverable = fourcc && v4l2::deliveredAs(*fourcc);
      if (deliverable)
        expected_formats.insert(std::string(pixelFormatName(*v4l2::deliveredAs(*fourcc))));
    } else if (deliverable) {
      const int w = std::stoi(m[2]), h = std::stoi(m[3]);
      if (w * h > expected_sensor.width * expected_sensor.height) expected_sensor = {w, h};
    }
  }
  ASSERT_TRUE(std::regex_search(info, m, std::regex("Card type\\s*: ([^\\n]*)")));
  const std::string card = m[1];
  ASSERT_TRUE(std::regex_search(info, m, std::regex("Bus info\\s*: ([^\\n]*)")));
  const std::string bus = m[1];

  const CameraListing listing = listCameras();
  EXPECT_TRUE(listing.problems.empty()) << listing.problems.front();
  // The output node is no camera.
  ASSERT_EQ(listing.cameras.size(), 1u);
  const CameraInfo& camera = listing.cameras.front();
  EXPECT_EQ(camera.uri, "v4l2:/dev/video0");
  EXPECT_EQ(camera.model, card);
  EXPECT_EQ(camera.serial, bus);
  EXPECT_EQ(std::set<std::string>(camera.pixel_formats.begin(), camera.pixel_formats.end()),
            expected_formats);
  EXPECT_EQ(camera.sensor.width, expected_sensor.width);
  EXPECT_EQ(camera.sensor.height, expected_sensor.height);
  EXPECT_EQ(makeCamera(camera.uri)->sensor().width, expected_sensor.width);
}

TEST(VividDevices, TheGainIsSetAndReadBackAndItsRangeIsTheDevices) {
  const int fds = gridscan::testing::openFdCount();
  {
    const std::string ctrls = vivid::v4l2Ctl("--list-ctrls");
    const long max = ctrlField(ctrls, "gain", "max");
    ASSERT_GT(max, 0) << ctrls;
    vivid::setControl(V4L2_CID_AUTOGAIN, 1);
    std::unique_ptr<Camera> camera = makeCamera("v4l2:/dev/video0");
    CameraConfig config = camera->config();
    // Opened: automatic gain off, at the gain the device had.
    const std::string opened = vivid::v4l2Ctl("--list-ctrls");
    EXPECT_EQ(ctrlField(opened, "gain_automatic", "value"), 0);
    EXPECT_EQ(config.gain, ctrlField(opened, "gain", "value"));
    config.width = 640;
    config.height = 360;
    config.gain = 42;
    camera->configure(config);
    EXPECT_EQ(camera->config().gain, 42);
    const std::string after = vivid::v4l2Ctl("--list-ctrls");
    EXPECT_EQ(ctrlField(after, "gain", "value"), 42);

    config.gain = double(max + 1);
    EXPECT_EQ(errorOf([&] { camera->configure(config); }),
              "v4l2:/dev/video0: gain " + std::to_string(max + 1) + " is outside the device's " +
                  std::to_string(ctrlField(ctrls, "gain", "min")) + " .. " + std::to_string(max) +
                  " (V4L2_CID_GAIN)");
    EXPECT_EQ(camera->config().gain, 42);  // the previous configuration stays

    // vivid has no exposure control: exposure stays what stands for the device's own.
    ASSERT_EQ(ctrls.find("exposure"), std::string::npos) << ctrls;
    EXPECT_EQ(camera->config().exposure_us, CameraConfig{}.exposure_us);
    config.gain = 42;
    config.exposure_us = 5000;
    EXPECT_EQ(errorOf([&] { camera->configure(config); }),
              "v4l2:/dev/video0: exposure 5000 us: the device has no exposure control, so "
              "exposure must stay at 10000 us, which stands for the device's own");
  }
  EXPECT_EQ(gridscan::testing::openFdCount(), fds);
}

TEST(VividDevices, ADeviceIsFoundByCardNameOrBusInfo) {
  const int fds = gridscan::testing::openFdCount();
  {
    // The output node has the same names; only the capture node is a camera.
    EXPECT_EQ(dynamic_cast<v4l2::V4l2Camera&>(*makeCamera("v4l2:vivid")).path(), "/dev/video0");
    EXPECT_EQ(dynamic_cast<v4l2::V4l2Camera&>(*makeCamera("v4l2:platform:vivid-000")).path(),
              "/dev/video0");
    EXPECT_EQ(errorOf([] { makeCamera("v4l2:nosuch-card"); }),
              "v4l2:nosuch-card: no capture device has the card name or bus info 'nosuch-card' "
              "(found: /dev/video0 'vivid' at platform:vivid-000)");
  }
  EXPECT_EQ(gridscan::testing::openFdCount(), fds);
}

TEST(VividDevices, BadInputIsNamedAndLeavesNoDescriptorOpen) {
  const int fds = gridscan::testing::openFdCount();
  EXPECT_EQ(errorOf([] { makeCamera("v4l2:/dev/video7"); }),
            "v4l2:/dev/video7: cannot open /dev/video7: No such file or directory");
  EXPECT_EQ(errorOf([] { makeCamera("v4l2:/dev/null"); }),
            "v4l2:/dev/null: VIDIOC_QUERYCAP (is it a V4L2 device?): Inappropriate ioctl for "
            "device");
  EXPECT_EQ(errorOf([] { makeCamera("v4l2:/dev/video1"); }),
            "v4l2:/dev/video1 (vivid): not a capture device (it offers video output, read/write, "
            "streaming; this backend needs video capture with streaming)");
  EXPECT_EQ(errorOf([] { makeCamera("v4l2:/dev/video0?format=MJPG"); }),
            "v4l2:/dev/video0?format=MJPG: format 'MJPG' is not one this backend delivers (it "
            "delivers GREY, YUYV, Y12, Y10, Y16)");
  EXPECT_EQ(gridscan::testing::openFdCount(), fds);

  {
    std::unique_ptr<Camera> camera = makeCamera("v4l2:/dev/video0");
    EXPECT_EQ(camera->config().trigger_mode, TriggerMode::Software);
    const SensorSize sensor = camera->sensor();
    CameraConfig config = camera->config();
    config.width = sensor.width + 2;
    EXPECT_EQ(errorOf([&] { camera->configure(config); }),
              "v4l2:/dev/video0: region " + regionText(config) + " does not fit the " +
                  std::to_string(sensor.width) + "x" + std::to_string(sensor.height) + " sensor");
    config.width = 100;
    config.height = 100;
    EXPECT_CONTAINS(errorOf([&] { camera->configure(config); }),
                    "v4l2:/dev/video0: region 100x100 at (0, 0): the device has no 100x100 GREY "
                    "frame (nearest ");
    EXPECT_CONTAINS(errorOf([&] { camera->configure(config); }), "it offers 320x180, 640x360");
    config.width = 320;
    config.height = 180;
    config.offset_x = 16;
    EXPECT_EQ(errorOf([&] { camera->configure(config); }),
              "v4l2:/dev/video0: region 320x180 at (16, 0): the device does not crop "
              "(VIDIOC_G_SELECTION has no crop bounds), so the offsets must be 0");
    config.offset_x = 0;
    config.trigger_mode = TriggerMode::Hardware;
    EXPECT_EQ(errorOf([&] { camera->configure(config); }),
              "v4l2:/dev/video0: hardware trigger (line 'Line0') is not available: V4L2 has no "
              "trigger input; use software trigger (emulated: the first frame exposed after "
              "trigger()) or free-run");
    config.trigger_mode = TriggerMode::FreeRun;
    camera->configure(config);
    EXPECT_EQ(camera->config().width, 320);
    camera->start();
    EXPECT_TRUE(camera->grab(std::chrono::milliseconds(2000)));
  }
  EXPECT_EQ(gridscan::testing::openFdCount(), fds);
}

}  // namespace
}  // namespace gridscan::drivers
