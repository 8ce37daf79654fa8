#include "sim/virtual_rig/virtual_rig.h"

#include <algorithm>
#include <string>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::sim {

VirtualRig::~VirtualRig() {
  abortRun();
}

void VirtualRig::load(const PatternSequence& sequence) {
  abortRun();
  auto copy = std::make_shared<const PatternSequence>(sequence);
  std::lock_guard lock(mutex_);
  showing_ = {std::move(copy), std::nullopt, showing_.view};
}

void VirtualRig::show(std::optional<int> pattern, int view) {
  if (view < 0 || view >= imager_.viewCount())
    throw Error("virtual rig: view " + std::to_string(view) + " is outside 0.." +
                std::to_string(imager_.viewCount() - 1));
  abortRun();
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
  light(pattern, view, std::chrono::steady_clock::now());
}

void VirtualRig::light(std::optional<int> pattern, int view,
                       std::chrono::steady_clock::time_point when) {
  showing_.pattern = pattern;
  showing_.view = view;
  if (!pattern) return;
  if (dropped_.count(++fired_)) return;
  pulses_.push_back({++last_pulse_, showing_, when});
  if (pulses_.size() > kPulseHistory) pulses_.pop_front();
  pulsed_.notify_all();
}

void VirtualRig::run(std::chrono::microseconds exposure, std::chrono::microseconds period,
                     int view) {
  if (view < 0 || view >= imager_.viewCount())
    throw Error("virtual rig: run on view " + std::to_string(view) + ", outside 0.." +
                std::to_string(imager_.viewCount() - 1));
  if (exposure.count() <= 0 || exposure > period)
    throw Error("virtual rig: run exposure " + std::to_string(exposure.count()) +
                " us must be positive and at most the period " + std::to_string(period.count()) +
                " us");
  abortRun();
  {
    std::lock_guard lock(mutex_);
    if (!showing_.sequence) throw Error("virtual rig: run before a sequence was loaded");
    if (period < shortest_run_period_)
      throw Error("virtual rig: run period " + std::to_string(period.count()) +
                  " us is shorter than the " + std::to_string(shortest_run_period_.count()) +
                  " us the simulated projector can keep");
  }
  imager_.prepare(view);
  runner_ = std::thread(&VirtualRig::play, this, exposure, period, view,
                        std::chrono::steady_clock::now());
}

void VirtualRig::play(std::chrono::microseconds exposure, std::chrono::microseconds period,
                      int view, std::chrono::steady_clock::time_point t0) {
  std::unique_lock lock(mutex_);
  const int count = showing_.sequence->count();
  // False when aborted before `when`.
  const auto waitUntil = [&](std::chrono::steady_clock::time_point when) {
    return !run_aborted_.wait_until(lock, when, [&] { return abort_run_; });
  };
  for (int k = 0; k < count; ++k) {
    const auto start = t0 + k * period;
    if (!waitUntil(start)) return;
    // Stamped with the schedule's time, not the moment this thread woke (see Pulse).
    light(k, view, start);
    if (exposure < period) {
      if (!waitUntil(start + exposure)) return;
      light(std::nullopt, view, start + exposure);
    }
  }
  if (waitUntil(t0 + count * period)) light(std::nullopt, view, t0 + count * period);
}

void VirtualRig::abortRun() {
  if (!runner_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    abort_run_ = true;
  }
  run_aborted_.notify_all();
  runner_.join();
  std::lock_guard lock(mutex_);
  abort_run_ = false;
  showing_.pattern.reset();  // an aborted run goes dark
}

void VirtualRig::setShortestRunPeriod(std::chrono::microseconds period) {
  std::lock_guard lock(mutex_);
  shortest_run_period_ = std::max(period, kShortestRunPeriod);
}

std::chrono::microseconds VirtualRig::shortestRunPeriod() const {
  std::lock_guard lock(mutex_);
  return shortest_run_period_;
}

void VirtualRig::dropPulses(const std::set<std::uint64_t>& fired_numbers) {
  std::lock_guard lock(mutex_);
  dropped_ = fired_numbers;
}

std::uint64_t VirtualRig::firedPulses() const {
  std::lock_guard lock(mutex_);
  return fired_;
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
