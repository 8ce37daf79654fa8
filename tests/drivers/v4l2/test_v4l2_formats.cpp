// The V4L2 backend's parts that need no device: the format table and its conversions, the URI, and
// what it says of a device that is not there. Against a real driver (vivid in a VM) it is tested
// in tests/drivers/v4l2/vm.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "drivers/camera/v4l2/device_uri.h"
#include "drivers/camera/v4l2/formats.h"
#include "drivers/camera/v4l2/software_trigger.h"
#include "drivers/factory.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers::v4l2 {
namespace {

using gridscan::testing::errorOf;

TEST(V4l2Formats, FourccNamesAreV4l2CtlsWithoutPadding) {
  EXPECT_EQ(fourccName(V4L2_PIX_FMT_GREY), "GREY");
  EXPECT_EQ(fourccName(V4L2_PIX_FMT_Y10), "Y10");
  EXPECT_EQ(fourccName(V4L2_PIX_FMT_Y16_BE), "Y16-BE");
  EXPECT_EQ(parseFourcc("Y12"), V4L2_PIX_FMT_Y12);
  EXPECT_EQ(parseFourcc("Y12 "), V4L2_PIX_FMT_Y12);
  EXPECT_EQ(parseFourcc("YUYV"), V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(parseFourcc(""), std::nullopt);
  EXPECT_EQ(parseFourcc("TOOLONG"), std::nullopt);
}

TEST(V4l2Formats, EachDeliverableFormatHasOnePixelFormat) {
  EXPECT_EQ(deliveredAs(V4L2_PIX_FMT_GREY), PixelFormat::Mono8);
  EXPECT_EQ(deliveredAs(V4L2_PIX_FMT_YUYV), PixelFormat::Mono8);
  EXPECT_EQ(deliveredAs(V4L2_PIX_FMT_Y10), PixelFormat::Mono12);
  EXPECT_EQ(deliveredAs(V4L2_PIX_FMT_Y12), PixelFormat::Mono12);
  EXPECT_EQ(deliveredAs(V4L2_PIX_FMT_Y16), PixelFormat::Mono16);
  EXPECT_EQ(deliveredAs(V4L2_PIX_FMT_MJPEG), std::nullopt);
  EXPECT_EQ(deliveredAs(V4L2_PIX_FMT_Y16_BE), std::nullopt);
  EXPECT_EQ(deliverableFourccs().size(), 5u);
}

TEST(V4l2Formats, TheDevicesOwnGreyscaleIsPreferred) {
  const std::vector<std::uint32_t> offered{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_Y10, V4L2_PIX_FMT_GREY,
                                           V4L2_PIX_FMT_Y12};
  EXPECT_EQ(chooseFourcc(PixelFormat::Mono8, offered, "dev"), V4L2_PIX_FMT_GREY);
  EXPECT_EQ(chooseFourcc(PixelFormat::Mono12, offered, "dev"), V4L2_PIX_FMT_Y12);
  EXPECT_EQ(chooseFourcc(PixelFormat::Mono8, {V4L2_PIX_FMT_YUYV}, "dev"), V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(chooseFourcc(PixelFormat::Mono12, {V4L2_PIX_FMT_Y10}, "dev"), V4L2_PIX_FMT_Y10);
  EXPECT_EQ(deliverablePixelFormats({V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_Y16, V4L2_PIX_FMT_YUYV}),
            (std::vector<std::string>{"Mono8", "Mono16"}));
}

TEST(V4l2Formats, AFormatTheDeviceLacksIsRefusedWithWhatItOffers) {
  const std::string error = errorOf([] {
    chooseFourcc(PixelFormat::Mono12, {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG}, "v4l2:x");
  });
  EXPECT_EQ(error,
            "v4l2:x: pixel format Mono12 needs Y12, Y10, which the device does not offer (it "
            "offers YUYV, MJPG)");
}

TEST(V4l2Formats, GreyRowsAreCopiedWithoutTheirPadding) {
  // 3x2 pixels in rows of 5 bytes; the padding holds 0xee, which must not show.
  const std::vector<std::uint8_t> data{1, 2, 3, 0xee, 0xee, 4, 5, 6};
  const FrameImage image = copyImage(V4L2_PIX_FMT_GREY, data.data(), data.size(), 3, 2, 5, "f");
  const auto& i = std::get<Image8>(image);
  EXPECT_EQ(std::vector<std::uint8_t>(i.row(0), i.row(0) + 3),
            (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_EQ(std::vector<std::uint8_t>(i.row(1), i.row(1) + 3),
            (std::vector<std::uint8_t>{4, 5, 6}));
}

TEST(V4l2Formats, YuyvGivesItsYSamples) {
  const std::vector<std::uint8_t> data{10, 128, 20, 129, 30, 130, 40, 131};  // Y0 U Y1 V ...
  const auto image = std::get<Image8>(copyImage(V4L2_PIX_FMT_YUYV, data.data(), 8, 4, 1, 8, "f"));
  EXPECT_EQ(std::vector<std::uint8_t>(image.row(0), image.row(0) + 4),
            (std::vector<std::uint8_t>{10, 20, 30, 40}));
}

TEST(V4l2Formats, Y10BecomesMono12AtFullScaleAndStrayHighBitsAreDropped) {
  // Little-endian words: 1023 (full scale), 1, and 0xfc01 (a 1 with stray high bits).
  const std::vector<std::uint8_t> y10{0xff, 0x03, 0x01, 0x00, 0x01, 0xfc};
  const auto image = std::get<Image16>(copyImage(V4L2_PIX_FMT_Y10, y10.data(), 6, 3, 1, 6, "f"));
  EXPECT_EQ(std::vector<std::uint16_t>(image.row(0), image.row(0) + 3),
            (std::vector<std::uint16_t>{4092, 4, 4}));
  const std::vector<std::uint8_t> y12{0xff, 0xff, 0x34, 0x12};
  const auto twelve = std::get<Image16>(copyImage(V4L2_PIX_FMT_Y12, y12.data(), 4, 2, 1, 4, "f"));
  EXPECT_EQ(std::vector<std::uint16_t>(twelve.row(0), twelve.row(0) + 2),
            (std::vector<std::uint16_t>{0x0fff, 0x0234}));
  const auto sixteen = std::get<Image16>(copyImage(V4L2_PIX_FMT_Y16, y12.data(), 4, 2, 1, 4, "f"));
  EXPECT_EQ(sixteen.row(0)[0], 0xffff);
}

TEST(V4l2Formats, ABufferTooSmallForItsFormatIsAnError) {
  const std::vector<std::uint8_t> data(100);
  const std::string error = errorOf([&] {
    copyImage(V4L2_PIX_FMT_Y16, data.data(), data.size(), 10, 10, 20, "v4l2:x: frame 3");
  });
  EXPECT_EQ(error, "v4l2:x: frame 3 holds 100 bytes, too few for 10x10 Y16 with 20 bytes per line");
  EXPECT_CONTAINS(errorOf([&] { copyImage(V4L2_PIX_FMT_MJPEG, data.data(), 100, 2, 2, 2, "f"); }),
                  "f is in MJPG, which this backend does not convert");
}

TEST(V4l2SoftwareTrigger, AFrameCountsAsExposedAfterTheTriggerByItsTimestampsSource) {
  v4l2_buffer buffer{};
  buffer.timestamp = {.tv_sec = 10, .tv_usec = 100'000};  // 10.1 s
  const std::int64_t interval = 25'000'000;               // 40 fps
  // End of frame (the default): the exposure may have begun two intervals before.
  buffer.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF;
  EXPECT_TRUE(exposedAfter(buffer, 10'050'000'000, interval));
  EXPECT_FALSE(exposedAfter(buffer, 10'050'000'001, interval));
  // Start of exposure: the timestamp says it.
  buffer.flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  EXPECT_TRUE(exposedAfter(buffer, 10'100'000'000, interval));
  EXPECT_FALSE(exposedAfter(buffer, 10'100'000'001, interval));
}

TEST(V4l2Uri, APathANameAndAFixedFormat) {
  DeviceUri uri = parseDeviceUri("/dev/video3", "v4l2:/dev/video3");
  EXPECT_EQ(uri.device, "/dev/video3");
  EXPECT_TRUE(uri.isPath());
  EXPECT_EQ(uri.fourcc, std::nullopt);
  uri = parseDeviceUri("platform:vivid-000?format=YUYV", "id");
  EXPECT_EQ(uri.device, "platform:vivid-000");
  EXPECT_FALSE(uri.isPath());
  EXPECT_EQ(uri.fourcc, V4L2_PIX_FMT_YUYV);
}

TEST(V4l2Uri, BadArgumentsAreNamed) {
  EXPECT_EQ(errorOf([] { parseDeviceUri("", "v4l2:"); }),
            "v4l2:: no device: name a node (v4l2:/dev/video0), a card name or a bus info");
  EXPECT_EQ(errorOf([] { parseDeviceUri("/dev/video0?fps=30", "v4l2:/dev/video0?fps=30"); }),
            "v4l2:/dev/video0?fps=30: unknown option 'fps=30' (the one option is format=)");
  EXPECT_EQ(errorOf([] { parseDeviceUri("/dev/video0?format=MJPG", "id"); }),
            "id: format 'MJPG' is not one this backend delivers (it delivers GREY, YUYV, Y12, "
            "Y10, Y16)");
}

TEST(V4l2Camera, IsBuiltInAndNamesAMissingDevice) {
  const std::vector<std::string> backends = cameraBackends();
  EXPECT_NE(std::find(backends.begin(), backends.end(), "v4l2"), backends.end());
  EXPECT_EQ(errorOf([] { makeCamera("v4l2:/dev/gridscan-nosuch-video"); }),
            "v4l2:/dev/gridscan-nosuch-video: cannot open /dev/gridscan-nosuch-video: No such "
            "file or directory");
}

}  // namespace
}  // namespace gridscan::drivers::v4l2
