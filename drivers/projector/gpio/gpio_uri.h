// The argument of a GPIO projector URI:
//   gpio:<line>[?<option>&...]     <line>: <chip>:<offset> (gpiochip0:3, /dev/gpiochip0:3, or a
//                                  chip's label) or a line's name (no ':')
// options: active-low (the trigger line), width=<duration> (the pulse, default 100us),
// period=<duration> (the shortest interval between pulses the projector takes, default 10ms),
// input=<line> (the projector's trigger out), input-active-low. A duration is an integer with
// ns, us, ms or s. docs/drivers.md, "The GPIO backend".
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

namespace gridscan::drivers::gpio {

struct LineSpec {
  std::string chip;  // empty: the line is found by name
  unsigned offset = 0;
  std::string name;  // the line's name, when chip is empty
  bool active_low = false;
};

struct GpioUri {
  LineSpec output;
  std::optional<LineSpec> input;
  std::chrono::nanoseconds width = std::chrono::microseconds(100);
  std::chrono::nanoseconds period = std::chrono::milliseconds(10);
};

// Throws gridscan::Error starting with `id` for an empty line, an offset that is not a number, an
// unknown, repeated or malformed option, a bad duration, or a width not shorter than the period.
GpioUri parseGpioUri(std::string_view argument, const std::string& id);

// "100us", "2ms": the shortest exact form, for messages.
std::string durationText(std::chrono::nanoseconds d);

}  // namespace gridscan::drivers::gpio
