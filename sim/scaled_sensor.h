// A smaller (or larger) sensor behind the same lens: the intrinsics rescaled to a new pixel grid
// with the same field of view. Tests and gridscan-simcam's --sensor use it to keep frames small.
#pragma once

#include "pipeline/core/camera_intrinsics.h"

namespace gridscan::sim {

// Throws gridscan::Error unless 16 <= width, height <= 8192.
CameraIntrinsics scaledSensor(const CameraIntrinsics& intrinsics, int width, int height);

}  // namespace gridscan::sim
