// PatternScreen: what a simulated projector lights. The in-process VirtualRig is one; the
// RemoteScreen of a gridscan-simcam process is the other. Each call returns once a camera
// triggered afterwards sees its effect; errors are gridscan::Error.
#pragma once

#include <chrono>
#include <optional>

#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::sim {

class PatternScreen {
 public:
  virtual ~PatternScreen() = default;

  virtual void load(const PatternSequence& sequence) = 0;
  // Pattern `pattern` of the loaded sequence, or dark (std::nullopt), on view `view` of the scene:
  // the turntable's position travels with the pattern, so one call says all a frame depends on.
  virtual void show(std::optional<int> pattern, int view) = 0;
  // Runs the loaded sequence on the screen's own clock and returns once it has begun: pattern k
  // lit `exposure` long from t0 + k * period (absolute steady-clock times, so lateness does not
  // add up), each pulsing the trigger line, dark after the last period. show() aborts a run, as
  // does another run(). Throws for a period shorter than the screen can keep, or no sequence.
  virtual void run(std::chrono::microseconds exposure, std::chrono::microseconds period,
                   int view) = 0;
};

}  // namespace gridscan::sim
