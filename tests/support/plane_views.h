// Views of a plane (a table) for tests of `gridscan process`: exact depths from cameras tilted
// apart about one axis, each with its pose, so that their overlaps are known and ICP must refuse
// to align them (a plane lets the pose slide).
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/depth_patch.h"

namespace gridscan::testing {

// View `view` of the world plane z = 0 from 400 mm, the camera tilted by 10 degrees a view about
// the world y axis, on a 160x120 camera: depth by ray-plane intersection.
inline DepthPatch planeView(int view, std::uint64_t scan = 5) {
  CameraIntrinsics c;
  c.width = 160, c.height = 120, c.fx = 200, c.fy = 200, c.cx = 79.5, c.cy = 59.5;
  DepthPatch patch(CameraModel::shared(c));
  // Looking down -z (camera z is world -z), turned about world y through the point under it.
  const Eigen::Matrix3d down = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(0.17453 * view, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Pose pose;
  pose.rotation = tilt * down;
  pose.translation = tilt * Eigen::Vector3d(0, 0, 400);
  patch.setPose(pose);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d ray = pose.rotation * patch.camera().ray(u, v).cast<double>();
      patch.depth()(u, v) = float(-pose.translation.z() / ray.z());
    }
  patch.metadata().scan_id = scan;
  patch.metadata().view = std::uint32_t(view);
  return patch;
}

}  // namespace gridscan::testing
