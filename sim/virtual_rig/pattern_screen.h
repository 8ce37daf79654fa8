// PatternScreen: what a simulated projector lights. The in-process VirtualRig is one; the
// RemoteScreen of a gridscan-simcam process is the other. Each call returns once a camera
// triggered afterwards sees its effect; errors are gridscan::Error.
#pragma once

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
};

}  // namespace gridscan::sim
