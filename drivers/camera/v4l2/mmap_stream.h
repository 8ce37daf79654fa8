// A streaming capture on a device node: mmap'd buffers, all queued at start. It exists exactly
// while streaming; its destructor stops the stream, unmaps the buffers and frees them in the
// driver, also when a step of the start threw.
#pragma once

#include <linux/videodev2.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera/v4l2/device_node.h"

namespace gridscan::drivers::v4l2 {

class MmapStream {
 public:
  // REQBUFS, QUERYBUF and mmap for `count` buffers, QBUF each, STREAMON. Throws gridscan::Error
  // naming the device and the step.
  MmapStream(const DeviceNode& node, int count);
  ~MmapStream();
  MmapStream(const MmapStream&) = delete;
  MmapStream& operator=(const MmapStream&) = delete;

  struct Filled {
    v4l2_buffer buffer;  // as DQBUF returned it: index, sequence, timestamp, flags, bytesused
    const std::uint8_t* data;
  };
  // The next filled buffer within `timeout`, std::nullopt when none came. Throws when the device
  // fails or is removed. The caller gives the buffer back with requeue().
  std::optional<Filled> dequeue(std::chrono::milliseconds timeout);
  // QBUF; its errno, 0 on success (a failure shows at the next dequeue()).
  int requeue(const v4l2_buffer& buffer) noexcept;
  // The buffers' timestamp flags (V4L2_BUF_FLAG_TIMESTAMP_MASK, V4L2_BUF_FLAG_TSTAMP_SRC_MASK), as
  // QUERYBUF reports them.
  std::uint32_t timestampFlags() const { return timestamp_flags_; }

 private:
  struct Mapping {
    void* data = nullptr;
    std::size_t length = 0;
  };
  void release() noexcept;

  const DeviceNode& node_;
  std::vector<Mapping> mappings_;
  bool requested_ = false;
  bool streaming_ = false;
  std::uint32_t timestamp_flags_ = 0;
};

}  // namespace gridscan::drivers::v4l2
