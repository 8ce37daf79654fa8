#include "sim/virtual_rig/virtual_rig.h"

#include <string>

#include "pipeline/core/error.h"

namespace gridscan::sim {

void VirtualRig::load(const PatternSequence& sequence) {
  auto copy = std::make_shared<const PatternSequence>(sequence);
  std::lock_guard lock(mutex_);
  showing_ = {std::move(copy), std::nullopt, showing_.view};
}

void VirtualRig::show(std::optional<int> pattern, int view) {
  if (view < 0 || view >= imager_.viewCount())
    throw Error("virtual rig: view " + std::to_string(view) + " is outside 0.." +
                std::to_string(imager_.viewCount() - 1));
  imager_.prepare(view);
  std::lock_guard lock(mutex_);
  if (pattern) {
    if (!showing_.sequence)
      throw Error("virtual rig: show pattern " + std::to_string(*pattern) +
                  " before a sequence was loaded");
    if (*pattern < 0 || *pattern >= showing_.sequence->count())
      throw Error("virtual rig: pattern " + std::to_string(*pattern) + " is outside 0.." +
                  std::to_string(showing_.sequence->count() - 1));
  }
  showing_.pattern = pattern;
  showing_.view = view;
  if (!pattern) return;
  pulses_.push_back({++last_pulse_, showing_});
  if (pulses_.size() > kPulseHistory) pulses_.pop_front();
  pulsed_.notify_all();
}

VirtualRig::Showing VirtualRig::showing() const {
  std::lock_guard lock(mutex_);
  return showing_;
}

std::uint64_t VirtualRig::lastPulse() const {
  std::lock_guard lock(mutex_);
  return last_pulse_;
}

std::optional<VirtualRig::Pulse> VirtualRig::waitForPulse(
    std::uint64_t after, std::chrono::steady_clock::time_point deadline) const {
  std::unique_lock lock(mutex_);
  if (!pulsed_.wait_until(lock, deadline, [&] { return last_pulse_ > after; })) return std::nullopt;
  for (const Pulse& pulse : pulses_)
    if (pulse.number > after) return pulse;
  return std::nullopt;  // unreachable: the newest pulse is always kept
}

}  // namespace gridscan::sim
