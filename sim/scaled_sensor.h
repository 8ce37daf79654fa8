// A smaller (or larger) camera sensor behind the same lens: the camera intrinsics rescaled to a new
// pixel grid with the same field of view. Tests and gridscan-simcam's --sensor use it to keep
// frames small.
#pragma once

#include "sim/rig_spec.h"

namespace gridscan::sim {

// `rig` with its camera's sensor `width` x `height`; throws gridscan::Error unless
// 16 <= width, height <= 8192.
RigSpec withSensor(RigSpec rig, int width, int height);

}  // namespace gridscan::sim
