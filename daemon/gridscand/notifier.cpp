#include "daemon/gridscand/notifier.h"

#include <systemd/sd-daemon.h>

#include <string>

namespace gridscan::daemon {

Notifier::Notifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0)
    watchdog_period_ = std::chrono::microseconds(usec / 2);
}

// A failure to notify is not the daemon's failure: systemd may be gone or not there at all.
void Notifier::ready(std::string_view status) {
  sd_notify(0, ("READY=1\nSTATUS=" + std::string(status)).c_str());
}

void Notifier::status(std::string_view status) {
  sd_notify(0, ("STATUS=" + std::string(status)).c_str());
}

void Notifier::watchdog() {
  if (watchdog_period_) sd_notify(0, "WATCHDOG=1");
}

void Notifier::stopping() {
  sd_notify(0, "STOPPING=1\nSTATUS=stopping");
}

}  // namespace gridscan::daemon
