#include "drivers/camera/v4l2/mmap_stream.h"

#include <poll.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "pipeline/core/error.h"

namespace gridscan::drivers::v4l2 {

MmapStream::MmapStream(const DeviceNode& node, int count) : node_(node) {
  try {
    v4l2_requestbuffers request{};
    request.count = std::uint32_t(count);
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    node_.ioctl(VIDIOC_REQBUFS, &request, "VIDIOC_REQBUFS (mmap buffers)");
    requested_ = true;
    if (request.count < 2)
      throw Error(node_.failure(
          "VIDIOC_REQBUFS gave " + std::to_string(request.count) + " buffer(s), too few to stream",
          ENOMEM));
    mappings_.reserve(request.count);  // so that recording a mapping cannot fail and leak it
    for (std::uint32_t i = 0; i < request.count; ++i) {
      v4l2_buffer buffer{};
      buffer.index = i;
      buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      buffer.memory = V4L2_MEMORY_MMAP;
      node_.ioctl(VIDIOC_QUERYBUF, &buffer, "VIDIOC_QUERYBUF " + std::to_string(i));
      void* data = ::mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, node_.fd(),
                          buffer.m.offset);
      if (data == MAP_FAILED) throw Error(node_.failure("mmap buffer " + std::to_string(i), errno));
      mappings_.push_back({data, buffer.length});
      timestamp_flags_ =
          buffer.flags & (V4L2_BUF_FLAG_TIMESTAMP_MASK | V4L2_BUF_FLAG_TSTAMP_SRC_MASK);
      node_.ioctl(VIDIOC_QBUF, &buffer, "VIDIOC_QBUF " + std::to_string(i));
    }
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    node_.ioctl(VIDIOC_STREAMON, &type, "VIDIOC_STREAMON");
    streaming_ = true;
  } catch (...) {
    release();
    throw;
  }
}

MmapStream::~MmapStream() {
  release();
}

// A destructor cannot report, and a removed device fails each step: every step is tried regardless.
void MmapStream::release() noexcept {
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    node_.tryIoctl(VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Mapping& m : mappings_) ::munmap(m.data, m.length);
  mappings_.clear();
  if (requested_) {
    v4l2_requestbuffers request{};
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    node_.tryIoctl(VIDIOC_REQBUFS, &request);
    requested_ = false;
  }
}

std::optional<MmapStream::Filled> MmapStream::dequeue(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool poll_failed = false;
  for (;;) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    const int error = node_.tryIoctl(VIDIOC_DQBUF, &buffer);
    if (!error) {
      if (buffer.index >= mappings_.size())
        throw Error(node_.failure("VIDIOC_DQBUF returned buffer " + std::to_string(buffer.index) +
                                      " of " + std::to_string(mappings_.size()),
                                  EINVAL));
      return Filled{buffer, static_cast<const std::uint8_t*>(mappings_[buffer.index].data)};
    }
    if (error != EAGAIN) throw Error(node_.failure("VIDIOC_DQBUF", error));
    // POLLERR with no buffer ready: the driver stopped the stream (a removed device says ENODEV
    // above instead).
    if (poll_failed) throw Error(node_.failure("the stream failed (poll reports an error)", EIO));

    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd p{.fd = node_.fd(), .events = POLLIN, .revents = 0};
    const int n = ::poll(&p, 1, int(std::min<std::int64_t>(left.count(), 1 << 30)));
    if (n < 0 && errno != EINTR) throw Error(node_.failure("poll", errno));
    poll_failed = n > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL)) && !(p.revents & POLLIN);
  }
}

int MmapStream::requeue(const v4l2_buffer& filled) noexcept {
  v4l2_buffer buffer{};
  buffer.index = filled.index;
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  return node_.tryIoctl(VIDIOC_QBUF, &buffer);
}

}  // namespace gridscan::drivers::v4l2
