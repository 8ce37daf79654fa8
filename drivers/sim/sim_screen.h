// SimScreen: what a simulated projector drives. The in-process SimRigState is one; the control
// link to a gridscan-simcam process is the other. Each call returns once a camera triggered
// afterwards sees its effect; errors are gridscan::Error.
#pragma once

#include <optional>

#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::drivers {

class SimScreen {
 public:
  virtual ~SimScreen() = default;

  virtual void load(const PatternSequence& sequence) = 0;
  // Pattern `pattern` of the loaded sequence, or dark (std::nullopt), on view `view` of the scene:
  // the turntable position travels with the pattern so one call says everything a frame depends
  // on.
  virtual void show(std::optional<int> pattern, int view) = 0;
};

}  // namespace gridscan::drivers
