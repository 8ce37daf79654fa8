// The embedded default rig: what `make demo` and the tests use when no calibration is given.
// A 1280x1024 camera with 4.8 um pixels behind a 16 mm lens, working at about 400 mm, and a
// 912x1140 projector like a LightCrafter 4500, 180 mm to the camera's right, converging on the
// camera's optical axis at 400 mm.
#pragma once

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/pose.h"

namespace gridscan::sim {

CameraIntrinsics defaultCameraIntrinsics();

// The LightCrafter 4500's diamond pixels are half as tall as they are wide, so fy = 2 fx. Its
// image is about 220 x 138 mm at 400 mm, a little larger than the camera's view.
CameraIntrinsics defaultProjectorIntrinsics();
// Maps camera-frame points into the projector frame.
Pose defaultCameraToProjector();

}  // namespace gridscan::sim
