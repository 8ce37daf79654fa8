// A smaller (or larger) camera sensor behind the same lens: the camera intrinsics rescaled to a new
// pixel grid with the same field of view. Tests and gridscan-simcam's --sensor use it to keep
// frames small.
#pragma once

#include <string_view>

#include "sim/rig_spec.h"

namespace gridscan::sim {

// `rig` with its camera's sensor `width` x `height`; throws gridscan::Error unless
// 16 <= width, height <= 8192.
RigSpec withSensor(RigSpec rig, int width, int height);

// `rig` with the sensor `size` names as WIDTHxHEIGHT ("320x256"); an empty `size` keeps the rig's.
// Throws gridscan::Error quoting `size` when it is not of that form or out of range.
RigSpec withSensor(RigSpec rig, std::string_view size);

}  // namespace gridscan::sim
