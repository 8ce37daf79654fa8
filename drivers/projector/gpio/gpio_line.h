// One GPIO line requested through libgpiod 1.6: found by chip and offset or by name, requested as
// an output (idle inactive) or as an input with edge events, released with its chip in the
// destructor. Every error names the URI and the line.
#pragma once

#include <gpiod.h>

#include <cstdint>
#include <string>
#include <vector>

#include "drivers/projector/gpio/gpio_uri.h"

namespace gridscan::drivers::gpio {

// An edge the input line saw: its logical direction (active-low honoured) and the kernel's
// CLOCK_MONOTONIC timestamp.
struct Edge {
  bool rising = false;
  std::int64_t monotonic_ns = 0;
};

class GpioLine {
 public:
  enum class Direction { kOutput, kInputEdges };

  // The consumer label gridscan requests lines with, as other programs' line info shows it.
  static constexpr const char* kConsumer = "gridscan";

  // Throws gridscan::Error starting with `id`: a chip that does not open, an offset beyond the
  // chip, a name no chip has, a line another consumer holds (naming it).
  GpioLine(const LineSpec& spec, Direction direction, const std::string& id);
  ~GpioLine();
  GpioLine(const GpioLine&) = delete;
  GpioLine& operator=(const GpioLine&) = delete;

  // Output: the logical value (1 = active).
  void set(bool active);
  // Input: the descriptor that polls readable when events wait, and reading them.
  int eventFd() const;
  std::vector<Edge> readEdges();
  // Drops the events queued so far (those from before start()).
  void discardPendingEdges();

  // "gpiochip0:3 (gpio-sim.0-node0)": the line as messages name it.
  const std::string& name() const { return name_; }

 private:
  std::string id_;
  std::string name_;
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
};

}  // namespace gridscan::drivers::gpio
