// The argument of a V4L2 camera URI: "v4l2:<device>[?format=<fourcc>]". <device> is a node's path
// ("/dev/video0") or what VIDIOC_QUERYCAP reports for one: its card name ("vivid") or bus info
// ("usb-0000:00:14.0-1"). format= fixes the V4L2 format the camera asks for, one of formats.h's
// (the choice is otherwise the backend's, GREY before YUYV for Mono8).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace gridscan::drivers::v4l2 {

struct DeviceUri {
  std::string device;
  std::optional<std::uint32_t> fourcc;

  bool isPath() const { return !device.empty() && device.front() == '/'; }
};

// Throws gridscan::Error starting with `id` for an empty device, an unknown option, or a format
// that is not a fourcc this backend delivers.
DeviceUri parseDeviceUri(std::string_view argument, const std::string& id);

}  // namespace gridscan::drivers::v4l2
