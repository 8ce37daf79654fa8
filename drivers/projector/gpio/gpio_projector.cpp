#include "drivers/projector/gpio/gpio_projector.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::drivers::gpio {
namespace {

std::int64_t nowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

// Sleeps until CLOCK_MONOTONIC reads `deadline_ns`, however often a signal interrupts.
void sleepUntil(std::int64_t deadline_ns) {
  const timespec ts{static_cast<time_t>(deadline_ns / 1000000000),
                    static_cast<long>(deadline_ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

// A run's first pulse is this far after run() returns, so that the thread is up and waiting.
constexpr std::int64_t kRunLeadNs = 2000000;

}  // namespace

GpioProjector::GpioProjector(std::string_view argument)
    : Projector("gpio:" + std::string(argument), ProjectorModes{true, true}),
      uri_(parseGpioUri(argument, id())),
      output_(uri_.output, GpioLine::Direction::kOutput, id()) {
  if (uri_.input)
    input_ = std::make_unique<GpioLine>(*uri_.input, GpioLine::Direction::kInputEdges, id());
}

GpioProjector::~GpioProjector() {
  abort_run_ = true;
  if (run_thread_.joinable()) run_thread_.join();
  stopWatching();
  try {
    output_.set(false);
  } catch (const Error&) {
    // Dark is the line's idle state, which it is in between pulses anyway.
  }
}

void GpioProjector::doLoad(const PatternSequence&) {
  // The patterns live in the projector; the sequence's count is what the base keeps.
  next_ = 0;
}

void GpioProjector::doStart() {
  {
    const std::lock_guard lock(mutex_);
    pulses_.clear();
    edges_.clear();
  }
  last_rise_ns_ = 0;
  run_error_ = nullptr;
  watch_error_ = nullptr;
  if (!input_) return;
  input_->discardPendingEdges();
  wake_fd_ = eventfd(0, EFD_CLOEXEC);
  if (wake_fd_ < 0) throw Error(id() + ": eventfd failed (" + std::strerror(errno) + ")");
  watcher_ = std::thread([this] { watchInput(); });
}

void GpioProjector::doStop() {
  abort_run_ = true;
  joinRun();
  stopWatching();
  output_.set(false);
  if (run_error_) std::rethrow_exception(std::exchange(run_error_, nullptr));
  if (watch_error_) std::rethrow_exception(std::exchange(watch_error_, nullptr));
}

void GpioProjector::doShow(int pattern_index) {
  if (run_thread_.joinable()) joinRun();
  if (run_error_) std::rethrow_exception(std::exchange(run_error_, nullptr));
  const int current = (next_ + patternCount() - 1) % patternCount();
  if (showing() && pattern_index == current) return;  // already on the screen
  if (pattern_index != next_)
    throw Error(id() + ": pattern " + std::to_string(pattern_index) +
                " out of order: the projector steps one pattern per pulse, so the next pulse "
                "shows pattern " +
                std::to_string(next_) + " (show 0, 1, ... in order after load())");
  // No sooner than `period` after the previous pulse: the projector takes no faster trigger.
  const std::int64_t earliest = last_rise_ns_ ? last_rise_ns_ + uri_.period.count() : 0;
  const Pulse pulse = pulseAt(std::max(earliest, nowNs()));
  const std::lock_guard lock(mutex_);
  pulses_.push_back(pulse);
}

void GpioProjector::doRun(const RunTiming& timing) {
  if (running_) throw Error(id() + ": run while a run is going (waitRun() or stop() first)");
  joinRun();
  if (run_error_) std::rethrow_exception(std::exchange(run_error_, nullptr));
  const std::chrono::nanoseconds period = timing.period;
  if (period < uri_.period)
    throw Error(id() + ": run timing: period " + durationText(period) +
                " is shorter than the projector's shortest, period=" + durationText(uri_.period) +
                " in its URI");
  if (next_ != 0)
    throw Error(id() + ": run from pattern " + std::to_string(next_) +
                ": a run pulses the whole sequence from pattern 0, and the pulses since load() "
                "left the projector at pattern " +
                std::to_string(next_));
  const std::int64_t first =
      std::max(nowNs() + kRunLeadNs, last_rise_ns_ ? last_rise_ns_ + uri_.period.count() : 0);
  const int count = patternCount();
  abort_run_ = false;
  running_ = true;
  // Keeps the next pulse after this run apart from its last.
  last_rise_ns_ = first + (count - 1) * period.count();
  run_thread_ = std::thread([this, first, count, step = period.count()] {
    // The kernel may otherwise end a sleep up to 50 us late to merge timers (timer slack); the
    // pulses want their deadlines. It costs wake-ups only on this thread.
    prctl(PR_SET_TIMERSLACK, 1UL);
    try {
      for (int i = 0; i < count && !abort_run_; ++i) {
        const Pulse pulse = pulseAt(first + i * step);
        const std::lock_guard lock(mutex_);
        pulses_.push_back(pulse);
      }
    } catch (...) {
      run_error_ = std::current_exception();
    }
    running_ = false;
  });
}

Pulse GpioProjector::pulseAt(std::int64_t deadline_ns) {
  Pulse p;
  p.deadline_ns = deadline_ns;
  sleepUntil(deadline_ns);
  p.rise_before_ns = nowNs();
  output_.set(true);
  p.rise_after_ns = nowNs();
  sleepUntil(deadline_ns + uri_.width.count());
  p.fall_before_ns = nowNs();
  output_.set(false);
  p.fall_after_ns = nowNs();
  last_rise_ns_ = std::max(last_rise_ns_, p.rise_before_ns);
  next_ = (next_ + 1) % patternCount();
  return p;
}

void GpioProjector::waitRun() {
  joinRun();
  if (run_error_) std::rethrow_exception(std::exchange(run_error_, nullptr));
}

void GpioProjector::joinRun() {
  if (run_thread_.joinable()) run_thread_.join();
}

std::vector<Pulse> GpioProjector::pulses() const {
  const std::lock_guard lock(mutex_);
  return pulses_;
}

std::vector<Edge> GpioProjector::inputEdges() const {
  const std::lock_guard lock(mutex_);
  return edges_;
}

std::vector<int> GpioProjector::unansweredPulses() const {
  if (!input_)
    throw Error(id() + ": no input line to check the pulses against (input= in the URI)");
  const std::lock_guard lock(mutex_);
  std::vector<int> out;
  std::size_t e = 0;
  for (std::size_t i = 0; i < pulses_.size(); ++i) {
    while (e < edges_.size() && edges_[e].monotonic_ns < pulses_[i].rise_before_ns) ++e;
    const bool last = i + 1 == pulses_.size();
    bool answered = false;
    for (; e < edges_.size() && (last || edges_[e].monotonic_ns < pulses_[i + 1].rise_before_ns);
         ++e)
      answered = answered || edges_[e].rising;
    if (!answered) out.push_back(static_cast<int>(i));
  }
  return out;
}

void GpioProjector::watchInput() {
  try {
    pollfd fds[2] = {{input_->eventFd(), POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    while (true) {
      if (poll(fds, 2, -1) < 0) {
        if (errno == EINTR) continue;
        throw Error(id() + ": poll on the input line failed (" + std::strerror(errno) + ")");
      }
      if (fds[1].revents) return;
      if (fds[0].revents & (POLLERR | POLLHUP))
        throw Error(id() + ": the input line " + input_->name() + " went away");
      const std::vector<Edge> edges = input_->readEdges();
      const std::lock_guard lock(mutex_);
      edges_.insert(edges_.end(), edges.begin(), edges.end());
    }
  } catch (...) {
    watch_error_ = std::current_exception();
  }
}

void GpioProjector::stopWatching() {
  if (!watcher_.joinable()) return;
  const std::uint64_t one = 1;
  if (write(wake_fd_, &one, sizeof one) != sizeof one) {
    // An eventfd below its maximum always takes a write; nothing else can stop the watcher.
    std::terminate();
  }
  watcher_.join();
  close(wake_fd_);
  wake_fd_ = -1;
}

}  // namespace gridscan::drivers::gpio
