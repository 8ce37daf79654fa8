// Checking frames from a gridscan-simcam by their pixels: the test's own sim::Imager with the rig
// and scene the simcam was started with re-renders each frame's shot (frame_check.h).
#pragma once

#include "drivers/camera.h"
#include "drivers/sim/simulated_projector.h"
#include "pipeline/patterns/pattern_sequence.h"
#include "sim/virtual_rig/imager.h"
#include "tests/support/simcam_process.h"

namespace gridscan::testing {

// The imager of a simcam started with `setup` (its 160x128 sensor).
sim::Imager truthFor(const SimcamSetup& setup);

sim::Shot shotFor(const PatternSequence& sequence, const drivers::CameraConfig& c, int view);

// Triggers `count` frames, pattern (i * 5) mod n and view (i / 100) mod 3, and checks each by its
// pixels; returns how many were checked.
int triggerAndCheck(drivers::Camera& camera, drivers::SimulatedProjector& projector,
                    const sim::Imager& truth, const PatternSequence& sequence, int count);

}  // namespace gridscan::testing
