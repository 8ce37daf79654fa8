// The V4L2 backend streaming from vivid, inside the VM (tests/vm/vm-run; the guest script loads
// vivid): each format the backend delivers, frames numbered without gaps and showing vivid's colour
// bars; frames vivid drops and breaks on purpose, counted.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <thread>

#include "drivers/camera/v4l2/formats.h"
#include "drivers/camera/v4l2/v4l2_camera.h"
#include "drivers/factory.h"
#include "tests/drivers/v4l2/vm/vivid.h"
#include "tests/support/error_text.h"
#include "tests/support/open_fds.h"

namespace gridscan::drivers {
namespace {

namespace vivid = gridscan::testing::vivid;
using std::chrono::milliseconds;

// 640x360 is the largest size vivid's webcam input streams at 40 fps.
constexpr int kWidth = 640, kHeight = 360;
constexpr int kFrames = 30;

std::int64_t realtimeNs() {
  timespec t{};
  ::clock_gettime(CLOCK_REALTIME, &t);
  return std::int64_t(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

std::unique_ptr<Camera> openAt640x360(const std::string& uri, PixelFormat format,
                                      TriggerMode trigger = TriggerMode::FreeRun) {
  std::unique_ptr<Camera> camera = makeCamera(uri);
  CameraConfig config = camera->config();
  config.width = kWidth;
  config.height = kHeight;
  config.pixel_format = format;
  config.trigger_mode = trigger;
  camera->configure(config);
  return camera;
}

struct Case {
  const char* uri;
  PixelFormat format;
  std::uint32_t fourcc;
};

class VividStream : public ::testing::TestWithParam<Case> {};

TEST_P(VividStream, FramesOfTheFormatAndSizeNumberedWithoutGapsShowTheColourBars) {
  const Case c = GetParam();
  const int fds = gridscan::testing::openFdCount();
  {
    std::unique_ptr<Camera> camera = openAt640x360(c.uri, c.format);
    const auto& v4l2 = dynamic_cast<const v4l2::V4l2Camera&>(*camera);
    EXPECT_EQ(v4l2.fourcc(), c.fourcc);
    EXPECT_EQ(camera->config().trigger_mode, TriggerMode::FreeRun);
    // The fastest interval vivid offers at this size, as v4l2-ctl reads it back.
    EXPECT_EQ(v4l2.frameInterval().numerator, 1u);
    EXPECT_EQ(v4l2.frameInterval().denominator, 40u);
    EXPECT_NE(vivid::v4l2Ctl("--get-parm").find("Frames per second: 40.000"), std::string::npos);

    camera->start();
    std::optional<Frame> first, last;
    for (int i = 0; i < kFrames; ++i) {
      std::optional<Frame> frame = camera->grab(milliseconds(2000));
      ASSERT_TRUE(frame) << "no frame " << i << " within 2 s";
      EXPECT_EQ(frame->pixel_format, c.format);
      EXPECT_EQ(frame->width(), kWidth);
      EXPECT_EQ(frame->height(), kHeight);
      EXPECT_EQ(frame->lost_before, 0u);
      EXPECT_EQ(vivid::colourBarProblem(*frame), "") << "frame " << frame->id;
      if (c.fourcc == V4L2_PIX_FMT_Y10) {
        EXPECT_EQ(std::get<Image16>(frame->image)(0, kHeight - 1) % 4, 0);
      }
      if (last) {
        EXPECT_EQ(frame->id, last->id + 1);
        EXPECT_GT(frame->device_timestamp_ns, last->device_timestamp_ns);
        EXPECT_GT(frame->host_timestamp_ns, last->host_timestamp_ns);
      }
      // Converted from CLOCK_MONOTONIC: within a minute of the host's wall clock, not decades off.
      EXPECT_LT(std::abs(frame->host_timestamp_ns - realtimeNs()), std::int64_t(60e9));
      if (!first) first = frame;
      last = std::move(frame);
    }
    const CameraStats stats = camera->stats();
    EXPECT_EQ(stats.frames, std::uint64_t(kFrames));
    EXPECT_EQ(stats.lost, 0u);
    EXPECT_EQ(stats.incomplete, 0u);
    const double seconds = double(last->device_timestamp_ns - first->device_timestamp_ns) / 1e9;
    std::printf("report: v4l2 %s %dx%d: %d frames at %.1f fps\n",
                std::string(pixelFormatName(c.format)).c_str(), kWidth, kHeight, kFrames,
                (kFrames - 1) / seconds);
    camera->stop();
  }
  EXPECT_EQ(gridscan::testing::openFdCount(), fds);
}

INSTANTIATE_TEST_SUITE_P(
    Formats, VividStream,
    ::testing::Values(Case{"v4l2:/dev/video0", PixelFormat::Mono8, V4L2_PIX_FMT_GREY},
                      Case{"v4l2:/dev/video0?format=YUYV", PixelFormat::Mono8, V4L2_PIX_FMT_YUYV},
                      Case{"v4l2:/dev/video0", PixelFormat::Mono12, V4L2_PIX_FMT_Y12},
                      Case{"v4l2:/dev/video0?format=Y10", PixelFormat::Mono12, V4L2_PIX_FMT_Y10},
                      Case{"v4l2:/dev/video0", PixelFormat::Mono16, V4L2_PIX_FMT_Y16}),
    [](const auto& info) { return v4l2::fourccName(info.param.fourcc); });

// Emulated: each trigger's frame shows what vivid drew after it, here its pattern switched between
// colour bars and black just before each trigger. Each trigger comes once every buffer holds a
// frame of the previous pattern, so a backend that took the next buffer would fail.
TEST(VividStream, ASoftwareTriggersFrameIsOneExposedAfterIt) {
  std::unique_ptr<Camera> camera =
      openAt640x360("v4l2:/dev/video0", PixelFormat::Mono8, TriggerMode::Software);
  camera->start();
  EXPECT_FALSE(camera->grab(milliseconds(200)));  // no trigger, no frame
  std::optional<std::uint64_t> previous;
  for (int k = 0; k < 8; ++k) {
    const bool black = k % 2 == 1;
    std::this_thread::sleep_for(milliseconds(200));  // 8 frames: the 4 buffers fill
    vivid::setControl(vivid::kTestPattern, black ? 5 : 0);
    camera->trigger(k);
    const std::optional<Frame> frame = camera->grab(milliseconds(2000));
    ASSERT_TRUE(frame) << "trigger " << k;
    EXPECT_EQ(frame->pattern_index, k);
    EXPECT_EQ(vivid::colourBarProblem(*frame).empty(), !black) << "trigger " << k;
    if (previous) {
      EXPECT_GT(frame->id, *previous);
    }
    previous = frame->id;
  }
  vivid::setControl(vivid::kTestPattern, 0);
  // Two triggers before a grab: two frames, in trigger order.
  camera->trigger(10);
  camera->trigger(11);
  const std::optional<Frame> first = camera->grab(milliseconds(2000));
  const std::optional<Frame> second = camera->grab(milliseconds(2000));
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->pattern_index, 10);
  EXPECT_EQ(second->pattern_index, 11);
  EXPECT_GT(second->id, first->id);
  EXPECT_FALSE(camera->grab(milliseconds(200)));
}

// The pattern check can fail: vivid's black test pattern does not pass it.
TEST(VividStream, ABlackFrameFailsTheColourBarCheck) {
  std::unique_ptr<Camera> camera = openAt640x360("v4l2:/dev/video0", PixelFormat::Mono8);
  vivid::setControl(vivid::kTestPattern, 5);
  camera->start();
  std::optional<Frame> frame;
  for (int i = 0; i < 3; ++i) frame = camera->grab(milliseconds(2000));  // past those under way
  vivid::setControl(vivid::kTestPattern, 0);
  ASSERT_TRUE(frame);
  EXPECT_CONTAINS(vivid::colourBarProblem(*frame), "bar 1 (0.000000) is not darker than bar 0");
}

TEST(VividStream, DroppedFramesAreCountedAsLostAndNoFrameIsATimeout) {
  std::unique_ptr<Camera> camera = openAt640x360("v4l2:/dev/video0", PixelFormat::Mono8);
  vivid::setControl(vivid::kPercentDroppedBuffers, 50);
  camera->start();
  std::uint64_t lost = 0;
  std::optional<std::uint64_t> previous;
  for (int i = 0; i < 20; ++i) {
    const std::optional<Frame> frame = camera->grab(milliseconds(2000));
    ASSERT_TRUE(frame);
    if (previous) {
      EXPECT_EQ(frame->id - *previous - 1, frame->lost_before);
    }
    previous = frame->id;
    lost += frame->lost_before;
  }
  EXPECT_GT(lost, 0u);
  EXPECT_EQ(camera->stats().lost, lost);
  // All dropped: no frame comes, and grab() says so when its timeout is up.
  vivid::setControl(vivid::kPercentDroppedBuffers, 100);
  for (int i = 0; i < 4; ++i) camera->grab(milliseconds(0));  // those filled before
  EXPECT_EQ(camera->grab(milliseconds(500)), std::nullopt);
  vivid::setControl(vivid::kPercentDroppedBuffers, 0);
  EXPECT_TRUE(camera->grab(milliseconds(2000)));
}

TEST(VividStream, ABrokenFrameIsCountedAndThrownAndTheStreamGoesOn) {
  std::unique_ptr<Camera> camera = openAt640x360("v4l2:/dev/video0", PixelFormat::Mono8);
  camera->start();
  ASSERT_TRUE(camera->grab(milliseconds(2000)));
  vivid::setControl(vivid::kInjectBufferError, 1);
  int broken = 0;
  for (int i = 0; i < 10 && broken == 0; ++i) {
    try {
      ASSERT_TRUE(camera->grab(milliseconds(2000)));
    } catch (const FrameIncomplete& e) {
      ++broken;
      EXPECT_NE(std::string(e.what()).find("v4l2:/dev/video0: frame "), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("V4L2_BUF_FLAG_ERROR"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(broken, 1);
  EXPECT_EQ(camera->stats().incomplete, 1u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(camera->grab(milliseconds(2000)));
}

TEST(VividStream, StopAndStartAgainStreamsAgain) {
  std::unique_ptr<Camera> camera = openAt640x360("v4l2:/dev/video0", PixelFormat::Mono8);
  for (int round = 0; round < 2; ++round) {
    camera->start();
    const std::optional<Frame> frame = camera->grab(milliseconds(2000));
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->lost_before, 0u);
    camera->stop();
  }
}

}  // namespace
}  // namespace gridscan::drivers
