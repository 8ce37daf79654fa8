// One open V4L2 device node: the file descriptor, owned, and its ioctls, retried on EINTR.
#pragma once

#include <linux/videodev2.h>

#include <cerrno>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gridscan::drivers::v4l2 {

class DeviceNode {
 public:
  // Opens `path` read-write and non-blocking (grab waits in poll(), with its timeout); throws
  // gridscan::Error starting with `id` when it cannot.
  DeviceNode(std::string path, std::string id);
  ~DeviceNode();
  DeviceNode(const DeviceNode&) = delete;
  DeviceNode& operator=(const DeviceNode&) = delete;

  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  const std::string& id() const { return id_; }

  // The ioctl's errno, 0 on success.
  int tryIoctl(unsigned long request, void* arg) const noexcept;
  // Throws gridscan::Error "<id>: <what>: <strerror>" when the ioctl fails.
  void ioctl(unsigned long request, void* arg, const std::string& what) const;
  // "<id>: <what>: <strerror(error)>", and for ENODEV that the device is gone.
  std::string failure(const std::string& what, int error) const;

  v4l2_capability capability() const;
  // The capabilities of this node: device_caps where the driver reports them per node.
  static std::uint32_t nodeCaps(const v4l2_capability& cap);
  static bool canCapture(const v4l2_capability& cap);
  static std::string card(const v4l2_capability& cap);
  static std::string busInfo(const v4l2_capability& cap);
  // "video capture, streaming" for messages.
  static std::string capsText(std::uint32_t caps);

  // The capture formats the device offers (ENUM_FMT), in its order.
  std::vector<std::uint32_t> formats() const;
  // The control, std::nullopt when the device lacks it or has it disabled.
  std::optional<v4l2_queryctrl> control(std::uint32_t id) const;
  std::int32_t getControl(std::uint32_t id, const std::string& name) const;
  void setControl(std::uint32_t id, std::int32_t value, const std::string& name) const;

 private:
  std::string path_;
  std::string id_;
  int fd_ = -1;
};

// The /dev/video* nodes, by number.
std::vector<std::string> videoNodes();

}  // namespace gridscan::drivers::v4l2
