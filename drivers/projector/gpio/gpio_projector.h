// A projector that a wire triggers, as a Projector: it holds its patterns and steps to the next on
// each pulse of a GPIO line (URI: gpio_uri.h). Host-stepped, show(k) emits one pulse, so patterns
// go in order (0, 1, ... and round again); projector-run, run() emits one pulse per pattern at
// absolute CLOCK_MONOTONIC deadlines on a thread of its own. An optional input line watches the
// projector's own trigger out, so that a pulse it missed shows. docs/drivers.md, "The GPIO
// backend".
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "drivers/projector.h"
#include "drivers/projector/gpio/gpio_line.h"
#include "drivers/projector/gpio/gpio_uri.h"

namespace gridscan::drivers::gpio {

// One pulse the backend drove: each edge lies between the CLOCK_MONOTONIC readings taken just
// before and just after its line was set (the set is one ioctl).
struct Pulse {
  std::int64_t deadline_ns = 0;  // when the pulse was due to begin
  std::int64_t rise_before_ns = 0;
  std::int64_t rise_after_ns = 0;
  std::int64_t fall_before_ns = 0;
  std::int64_t fall_after_ns = 0;
};

class GpioProjector final : public Projector {
 public:
  // `argument` is the URI's, after "gpio:". Throws gridscan::Error naming the URI for a bad
  // argument or a line that cannot be had (gpio_line.h).
  explicit GpioProjector(std::string_view argument);
  ~GpioProjector() override;

  const GpioUri& uri() const { return uri_; }
  const std::string& outputLine() const { return output_.name(); }

  // Blocks until the run's last pulse has ended; rethrows what made the run fail. Returns at once
  // when no run is going.
  void waitRun();

  // Since start(): the pulses driven, and the edges the input line saw (empty without input=).
  // Comparing the input's rising edges with the pulses shows a pulse the projector missed. A
  // failure to read the input line ends its watching; stop() throws it.
  std::vector<Pulse> pulses() const;
  std::vector<Edge> inputEdges() const;
  // The pulses (indices into pulses()) that the input line saw no rising edge for: none from the
  // pulse's rise until the next pulse's (the last: until now). Call it once the projector's
  // trigger out has had time to answer the last pulse. Throws without input=.
  std::vector<int> unansweredPulses() const;

 private:
  void doLoad(const PatternSequence& sequence) override;
  void doStart() override;
  void doStop() override;
  void doShow(int pattern_index) override;
  void doRun(const RunTiming& timing) override;

  Pulse pulseAt(std::int64_t deadline_ns);
  void joinRun();
  void watchInput();
  void stopWatching();

  GpioUri uri_;
  GpioLine output_;
  std::unique_ptr<GpioLine> input_;
  // The pattern the device shows after its next pulse: pulses counted since load().
  int next_ = 0;
  std::int64_t last_rise_ns_ = 0;  // 0: no pulse since start()

  std::thread run_thread_;
  std::atomic<bool> abort_run_{false};
  std::atomic<bool> running_{false};  // a run's thread has pulses to go
  std::exception_ptr run_error_;

  std::thread watcher_;
  int wake_fd_ = -1;  // an eventfd that ends the watcher
  std::exception_ptr watch_error_;

  mutable std::mutex mutex_;  // guards pulses_ and edges_
  std::vector<Pulse> pulses_;
  std::vector<Edge> edges_;
};

}  // namespace gridscan::drivers::gpio
