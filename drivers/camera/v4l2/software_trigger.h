// V4L2 has no per-frame trigger, so software trigger mode is emulated: trigger() notes the time,
// and its frame is the first whose whole exposure came after it, judged by the buffer's timestamp
// (CLOCK_MONOTONIC, as the trigger's). Earlier frames are stale and skipped.
#pragma once

#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <optional>

namespace gridscan::drivers::v4l2 {

// CLOCK_MONOTONIC and CLOCK_REALTIME now, ns.
std::int64_t monotonicNs();
std::int64_t realtimeNs();
// A buffer's timestamp, ns.
std::int64_t timestampNs(const v4l2_buffer& buffer);

// Whether the frame in `buffer` began its exposure at or after `trigger_ns` (CLOCK_MONOTONIC).
// A start-of-exposure timestamp says so directly. An end-of-frame one is at most two frame
// intervals after the exposure began, on a sensor that streams at `interval_ns` (its exposure and
// its readout each last at most one interval), so the frame must end that much after the trigger.
bool exposedAfter(const v4l2_buffer& buffer, std::int64_t trigger_ns, std::int64_t interval_ns);

// The triggers whose frames grab() has not returned yet, oldest first.
class SoftwareTriggers {
 public:
  struct Trigger {
    int pattern_index;
    std::int64_t monotonic_ns;
  };
  void add(int pattern_index) { pending_.push_back({pattern_index, monotonicNs()}); }
  std::optional<Trigger> oldest() const {
    return pending_.empty() ? std::nullopt : std::optional(pending_.front());
  }
  void done() { pending_.pop_front(); }
  void clear() { pending_.clear(); }

 private:
  std::deque<Trigger> pending_;
};

}  // namespace gridscan::drivers::v4l2
