#include "drivers/camera/v4l2/device_node.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::drivers::v4l2 {
namespace {

// QUERYCAP's strings are NUL-terminated unless they fill their array.
std::string capString(const __u8* bytes, std::size_t size) {
  const char* s = reinterpret_cast<const char*>(bytes);
  std::size_t n = 0;
  while (n < size && s[n]) ++n;
  return std::string(s, n);
}

}  // namespace

DeviceNode::DeviceNode(std::string path, std::string id)
    : path_(std::move(path)), id_(std::move(id)) {
  do {
    fd_ = ::open(path_.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throw Error(failure("cannot open " + path_, errno));
}

DeviceNode::~DeviceNode() {
  ::close(fd_);
}

int DeviceNode::tryIoctl(unsigned long request, void* arg) const noexcept {
  int r;
  do {
    r = ::ioctl(fd_, request, arg);
  } while (r < 0 && errno == EINTR);
  return r < 0 ? errno : 0;
}

void DeviceNode::ioctl(unsigned long request, void* arg, const std::string& what) const {
  if (const int error = tryIoctl(request, arg)) throw Error(failure(what, error));
}

std::string DeviceNode::failure(const std::string& what, int error) const {
  std::string out = id_ + ": " + what + ": " + std::strerror(error);
  if (error == ENODEV) out += " (the device was removed)";
  return out;
}

v4l2_capability DeviceNode::capability() const {
  v4l2_capability cap{};
  ioctl(VIDIOC_QUERYCAP, &cap, "VIDIOC_QUERYCAP (is it a V4L2 device?)");
  return cap;
}

std::uint32_t DeviceNode::nodeCaps(const v4l2_capability& cap) {
  return (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
}

bool DeviceNode::canCapture(const v4l2_capability& cap) {
  const std::uint32_t caps = nodeCaps(cap);
  return (caps & V4L2_CAP_VIDEO_CAPTURE) && (caps & V4L2_CAP_STREAMING);
}

std::string DeviceNode::card(const v4l2_capability& cap) {
  return capString(cap.card, sizeof cap.card);
}

std::string DeviceNode::busInfo(const v4l2_capability& cap) {
  return capString(cap.bus_info, sizeof cap.bus_info);
}

std::string DeviceNode::capsText(std::uint32_t caps) {
  static constexpr std::pair<std::uint32_t, const char*> kNames[] = {
      {V4L2_CAP_VIDEO_CAPTURE, "video capture"},
      {V4L2_CAP_VIDEO_CAPTURE_MPLANE, "multi-planar video capture"},
      {V4L2_CAP_VIDEO_OUTPUT, "video output"},
      {V4L2_CAP_VIDEO_OUTPUT_MPLANE, "multi-planar video output"},
      {V4L2_CAP_VIDEO_M2M, "memory-to-memory"},
      {V4L2_CAP_VIDEO_M2M_MPLANE, "multi-planar memory-to-memory"},
      {V4L2_CAP_META_CAPTURE, "metadata capture"},
      {V4L2_CAP_VBI_CAPTURE, "VBI capture"},
      {V4L2_CAP_RADIO, "radio"},
      {V4L2_CAP_SDR_CAPTURE, "SDR capture"},
      {V4L2_CAP_TOUCH, "touch"},
      {V4L2_CAP_READWRITE, "read/write"},
      {V4L2_CAP_STREAMING, "streaming"},
  };
  std::string out;
  for (const auto& [bit, name] : kNames)
    if (caps & bit) out += (out.empty() ? "" : ", ") + std::string(name);
  return out.empty() ? "none" : out;
}

std::vector<std::uint32_t> DeviceNode::formats() const {
  std::vector<std::uint32_t> out;
  v4l2_fmtdesc desc{};
  desc.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  for (desc.index = 0;; ++desc.index) {
    const int error = tryIoctl(VIDIOC_ENUM_FMT, &desc);
    if (error == EINVAL) break;  // past the last format
    if (error) throw Error(failure("VIDIOC_ENUM_FMT", error));
    out.push_back(desc.pixelformat);
  }
  return out;
}

std::optional<v4l2_queryctrl> DeviceNode::control(std::uint32_t id) const {
  v4l2_queryctrl query{};
  query.id = id;
  const int error = tryIoctl(VIDIOC_QUERYCTRL, &query);
  if (error == EINVAL) return std::nullopt;
  if (error) throw Error(failure("VIDIOC_QUERYCTRL", error));
  if (query.flags & V4L2_CTRL_FLAG_DISABLED) return std::nullopt;
  return query;
}

std::int32_t DeviceNode::getControl(std::uint32_t id, const std::string& name) const {
  v4l2_control c{.id = id, .value = 0};
  ioctl(VIDIOC_G_CTRL, &c, "reading " + name);
  return c.value;
}

void DeviceNode::setControl(std::uint32_t id, std::int32_t value, const std::string& name) const {
  v4l2_control c{.id = id, .value = value};
  ioctl(VIDIOC_S_CTRL, &c, "setting " + name + " to " + std::to_string(value));
}

std::vector<std::string> videoNodes() {
  std::vector<std::pair<long, std::string>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("video", 0) != 0 || name.size() == 5 || name.size() > 12 ||
        name.find_first_not_of("0123456789", 5) != std::string::npos)
      continue;
    found.emplace_back(std::stol(name.substr(5)), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

}  // namespace gridscan::drivers::v4l2
