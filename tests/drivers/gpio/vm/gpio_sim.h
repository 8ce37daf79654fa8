// What the GPIO tests inside the VM need beside the backend: the gpio-sim chip that guest.sh
// makes, its lines read and pulled from the simulator's side (sysfs), and a sampler that watches
// an output line from there.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "drivers/projector/gpio/gpio_projector.h"

namespace gridscan::testing::gpio_sim {

// guest.sh: one bank of kLines lines; line kNamedLine is named kLineName.
inline constexpr unsigned kLines = 8;
inline constexpr unsigned kNamedLine = 5;
inline constexpr const char* kLineName = "projector-trigger";

// The bank's gpiochip ("gpiochip0"), as configfs names it.
std::string chipName();
// "gpio:<chip>:<offset>" and the options.
std::string uri(unsigned offset, const std::string& options = "");
// The factory's projector for `uri`, as the GPIO backend's class.
std::unique_ptr<drivers::gpio::GpioProjector> openProjector(const std::string& uri);

// The line's value as the simulator sees it (an output's level, an input's pull): 0 or 1.
int value(unsigned offset);
// Drives an input from the simulator's side: pull-up or pull-down.
void pull(unsigned offset, bool up);

std::int64_t nowNs();

// A level change seen by sampling a line's sim value: it happened after the sample before it
// began (after_ns) and before the sample that saw it ended (before_ns).
struct Transition {
  bool rising = false;
  std::int64_t after_ns = 0;
  std::int64_t before_ns = 0;
};

// Samples a line's sim value on a thread of its own, as fast as sysfs answers, until destroyed.
// `on_change` (optional) runs on that thread for each transition, in order.
class Sampler {
 public:
  explicit Sampler(unsigned offset, std::function<void(const Transition&)> on_change = {});
  ~Sampler();
  Sampler(const Sampler&) = delete;
  Sampler& operator=(const Sampler&) = delete;

  std::vector<Transition> transitions() const;
  // The samples taken and the time they took, for the sampling interval.
  std::int64_t samples() const { return samples_; }
  std::int64_t sampledNs() const { return last_ns_ - first_ns_; }

 private:
  void loop(unsigned offset);

  std::function<void(const Transition&)> on_change_;
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> samples_{0};
  std::atomic<std::int64_t> first_ns_{0};
  std::atomic<std::int64_t> last_ns_{0};
  mutable std::mutex mutex_;
  std::vector<Transition> transitions_;
  std::thread thread_;
};

// Percentiles for the report: median, 99th, worst of `values` (sorted here).
struct Spread {
  double median = 0, p99 = 0, worst = 0;
};
Spread spread(std::vector<double> values);

}  // namespace gridscan::testing::gpio_sim
