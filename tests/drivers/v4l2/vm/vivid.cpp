#include "tests/drivers/v4l2/vm/vivid.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <variant>
#include <vector>

namespace gridscan::testing::vivid {

void setControl(std::uint32_t id, std::int32_t value) {
  const int fd = ::open(kCapture, O_RDWR);
  ASSERT_GE(fd, 0) << "open " << kCapture;
  v4l2_control control{.id = id, .value = value};
  EXPECT_EQ(::ioctl(fd, VIDIOC_S_CTRL, &control), 0) << "VIDIOC_S_CTRL " << std::hex << id;
  ::close(fd);
}

void setInput(int index) {
  const int fd = ::open(kCapture, O_RDWR);
  ASSERT_GE(fd, 0) << "open " << kCapture;
  EXPECT_EQ(::ioctl(fd, VIDIOC_S_INPUT, &index), 0) << "VIDIOC_S_INPUT " << index;
  ::close(fd);
}

std::string v4l2Ctl(const std::string& arguments) {
  const std::string command = std::string("v4l2-ctl -d ") + kCapture + " " + arguments;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) {
    ADD_FAILURE() << "cannot run " << command;
    return "";
  }
  std::string out;
  std::array<char, 4096> chunk{};
  for (std::size_t n; (n = std::fread(chunk.data(), 1, chunk.size(), pipe)) > 0;)
    out.append(chunk.data(), n);
  EXPECT_EQ(::pclose(pipe), 0) << command << " failed:\n" << out;
  return out;
}

std::string colourBarProblem(const drivers::Frame& frame) {
  const int width = frame.width(), height = frame.height();
  const double full_scale = frame.pixel_format == PixelFormat::Mono8    ? 255
                            : frame.pixel_format == PixelFormat::Mono12 ? 4095
                                                                        : 65535;
  auto at = [&](int u, int v) {
    return std::visit([&](const auto& image) { return double(image(u, v)); }, frame.image);
  };
  std::vector<double> bars;
  for (int bar = 0; bar < 8; ++bar) {
    // Away from the edges, where a bar may blend into the next.
    const int u0 = bar * width / 8 + width / 64, u1 = (bar + 1) * width / 8 - width / 64;
    double lo = 1e300, hi = -1e300;
    for (int v = height * 3 / 4; v < height; ++v)
      for (int u = u0; u < u1; ++u) {
        lo = std::min(lo, at(u, v));
        hi = std::max(hi, at(u, v));
      }
    if (hi - lo > 0.02 * full_scale)
      return "bar " + std::to_string(bar) + " is not of one luma: " + std::to_string(lo) + " .. " +
             std::to_string(hi);
    bars.push_back((lo + hi) / 2);
  }
  for (int bar = 1; bar < 8; ++bar)
    if (bars[bar] > bars[bar - 1] - 0.03 * full_scale)
      return "bar " + std::to_string(bar) + " (" + std::to_string(bars[bar]) +
             ") is not darker than bar " + std::to_string(bar - 1) + " (" +
             std::to_string(bars[bar - 1]) + ")";
  return "";
}

namespace {

void writeSysfs(const std::string& path, const std::string& value) {
  std::ofstream out(path);
  out << value;
  out.flush();
  EXPECT_TRUE(out.good()) << "writing " << value << " to " << path;
}

}  // namespace

void unbindVivid() {
  writeSysfs("/sys/bus/platform/drivers/vivid/unbind", "vivid.0");
}

bool bindVivid() {
  writeSysfs("/sys/bus/platform/drivers/vivid/bind", "vivid.0");
  for (int i = 0; i < 100; ++i) {
    if (std::filesystem::exists(kCapture)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace gridscan::testing::vivid
