// Reading a frame's pattern from its pixels alone: the test keeps its own sim::Imager (the same rig
// and scene as the device under test, but not the device's) and re-renders the frame's shot with
// the frame id as noise seed, which must reproduce the frame exactly.
#pragma once

#include "drivers/frame.h"
#include "sim/virtual_rig/imager.h"

namespace gridscan::testing {

// `expected` when the frame equals its render exactly; else another pattern of the sequence whose
// render it equals; else drivers::Frame::kUnknownPattern. `shot` gives everything but pattern and
// seed.
int patternShown(const drivers::Frame& frame, const sim::Imager& truth, sim::Shot shot,
                 int expected);

// True when no two patterns of the shot's sequence render alike, so that an exact match names one.
bool patternsDistinct(const sim::Imager& truth, sim::Shot shot);

}  // namespace gridscan::testing
