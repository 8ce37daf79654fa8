#include "sim/default_rig.h"

#include <Eigen/Geometry>

#include "pipeline/core/camera_model.h"

namespace gridscan::sim {

CameraIntrinsics defaultCameraIntrinsics() {
  CameraIntrinsics c;
  c.width = 1280;
  c.height = 1024;
  c.fx = 16.0 / 0.0048;  // focal length over pixel pitch
  c.fy = c.fx;
  c.cx = 639.5 + 3.2;  // a real lens is never centred exactly
  c.cy = 511.5 - 2.1;
  c.distortion = {-0.12, 0.18, 4e-4, -3e-4, -0.05};
  return c;
}

CameraIntrinsics defaultProjectorIntrinsics() {
  CameraIntrinsics p;
  p.width = 912;
  p.height = 1140;
  p.fx = 1658;  // 912 columns over about 220 mm at 400 mm
  p.fy = 2 * p.fx;
  p.cx = 455.5 + 1.5;
  p.cy = 569.5 - 2.5;
  p.distortion = {-0.04, 0.01, 1e-4, -1e-4, 0};
  return p;
}

Pose defaultCameraToProjector() {
  // The projector sits 180 mm to the camera's right and aims its axis at the camera's axis 400 mm
  // out, with a small roll as a real mount has.
  const Eigen::Vector3d centre(180, 0, 0), target(0, 0, 400);
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  Eigen::Matrix3d projector_to_camera;
  projector_to_camera << x, z.cross(x), z;
  projector_to_camera = projector_to_camera * Eigen::AngleAxisd(0.007, Eigen::Vector3d::UnitZ());
  Pose camera_to_projector;
  camera_to_projector.rotation = projector_to_camera.transpose();
  camera_to_projector.translation = -camera_to_projector.rotation * centre;
  return camera_to_projector;
}

}  // namespace gridscan::sim
