#include "drivers/camera/v4l2/software_trigger.h"

#include <time.h>

namespace gridscan::drivers::v4l2 {
namespace {

std::int64_t clockNs(clockid_t clock) {
  timespec t{};
  ::clock_gettime(clock, &t);
  return std::int64_t(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

std::int64_t monotonicNs() {
  return clockNs(CLOCK_MONOTONIC);
}

std::int64_t realtimeNs() {
  return clockNs(CLOCK_REALTIME);
}

std::int64_t timestampNs(const v4l2_buffer& buffer) {
  return std::int64_t(buffer.timestamp.tv_sec) * 1'000'000'000 +
         std::int64_t(buffer.timestamp.tv_usec) * 1000;
}

bool exposedAfter(const v4l2_buffer& buffer, std::int64_t trigger_ns, std::int64_t interval_ns) {
  const bool start_of_exposure =
      (buffer.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  return timestampNs(buffer) - (start_of_exposure ? 0 : 2 * interval_ns) >= trigger_ns;
}

}  // namespace gridscan::drivers::v4l2
