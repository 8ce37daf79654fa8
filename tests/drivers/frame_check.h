// Reading a frame's pattern from its pixels alone: the test keeps its own SimImager (the same rig
// and scene as the device under test, but not the device's) and re-renders the frame's shot with
// the frame id as noise seed, which must reproduce the frame exactly.
#pragma once

#include "drivers/frame.h"
#include "drivers/sim/sim_imager.h"

namespace gridscan::drivers::testing {

// `expected` when the frame equals its render exactly; else another pattern of the sequence whose
// render it equals; else Frame::kUnknownPattern. `shot` gives everything but pattern and seed.
int patternShown(const Frame& frame, const SimImager& truth, SimShot shot, int expected);

// True when no two patterns of the shot's sequence render alike, so that an exact match names one.
bool patternsDistinct(const SimImager& truth, SimShot shot);

}  // namespace gridscan::drivers::testing
