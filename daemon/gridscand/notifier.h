// Notifier: gridscand's word to systemd through sd_notify (READY=1, STATUS=, WATCHDOG=1,
// STOPPING=1). Outside systemd ($NOTIFY_SOCKET unset) every call does nothing. Thread-safe.
#pragma once

#include <chrono>
#include <optional>
#include <string_view>

namespace gridscan::daemon {

class Notifier {
 public:
  Notifier();

  void ready(std::string_view status);
  void status(std::string_view status);
  void watchdog();
  void stopping();
  // Half of WatchdogSec= when systemd asks for keep-alives ($WATCHDOG_USEC), the longest the
  // acquisition loop may go without one.
  std::optional<std::chrono::microseconds> watchdogPeriod() const { return watchdog_period_; }

 private:
  std::optional<std::chrono::microseconds> watchdog_period_;
};

}  // namespace gridscan::daemon
