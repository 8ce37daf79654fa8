// The 16-bit PNG depth export: a patch's depth (z in the camera frame) as a 16-bit grayscale PNG,
// value = round(depth / unit), 0 = no point, and beside it `<stem>.camera.json` with the size,
// K, D (plumb_bob = OpenCV's k1 k2 p1 p2 k3), the unit, Open3D's depth scale (units per metre) and
// the pose camera to world (16 numbers, row-major).
#pragma once

#include <filesystem>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/pose.h"

namespace gridscan {

// `unit_mm` = 0 picks the smallest of 0.001, 0.002, 0.005, ... 0.5, 1 mm for which the largest
// depth fits in 65535. An explicit unit must be positive and large enough for the largest depth.
// Both files are written atomically (a temporary beside each, renamed over it). Throws
// gridscan::Error when the unit is too small, a depth is not positive, the largest depth exceeds
// 65535 mm (automatic unit), or a file cannot be written.
void writePngDepth(const std::filesystem::path& png, const DepthPatch& patch, double unit_mm = 0);

// `<stem>.camera.json` in the directory of `png`.
std::filesystem::path pngDepthCameraPath(const std::filesystem::path& png);

struct PngDepth {
  Grid<float> depth_mm;  // NaN where the PNG holds 0
  double unit_mm = 0;
  CameraIntrinsics intrinsics;
  Pose camera_to_world;
};

// Reads the PNG and its camera json. Throws gridscan::Error naming the file and the problem when
// either is missing or broken, the image is not 16-bit grayscale, or the sizes differ.
PngDepth readPngDepth(const std::filesystem::path& png);

}  // namespace gridscan
