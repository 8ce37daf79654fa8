// ProjectorModel and RigModel. The projector is modelled as an inverse camera with the same lens
// model; the rig is a camera, a projector and the rigid transform between them.
#pragma once

#include <memory>
#include <optional>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/camera_model.h"
#include "pipeline/core/pose.h"

namespace gridscan {

struct ProjectorModel {
  // width/height are the projector's native resolution (DMD columns and rows).
  CameraIntrinsics intrinsics;

  // Projector-frame point -> projector pixel.
  Eigen::Vector2d project(const Eigen::Vector3d& point) const { return intrinsics.project(point); }
};

// One standard deviation of each intrinsic, in its own unit (pixels; distortion unitless).
struct IntrinsicsSigma {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion distortion;
};

// What a calibration knows about its own accuracy (calib/; docs/calibration.md): standard
// deviations from the solver's covariance, with the residual noise it was scaled by.
struct RigUncertainty {
  IntrinsicsSigma camera;
  IntrinsicsSigma projector;
  // camera_to_projector: a small rotation about the projector's x, y, z axes (radians), and the
  // translation (mm).
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d translation_mm = Eigen::Vector3d::Zero();
  double baseline_mm = 0;    // of the distance between the two centres
  double camera_rms_px = 0;  // reprojection RMS per coordinate of the solution
  double projector_rms_px = 0;
  int views = 0;    // board views used
  int corners = 0;  // corner observations used
  double working_distance_mm = 0;
  // At the working distance over the image (max): the projection of a point into the camera and
  // into the projector (1-sigma radius, pixels), and the triangulated depth (mm).
  double camera_projection_px = 0;
  double projector_projection_px = 0;
  double depth_mm = 0;
};

struct RigModel {
  std::shared_ptr<const CameraModel> camera;
  ProjectorModel projector;
  Pose camera_to_projector;                   // maps camera-frame points into the projector frame
  std::optional<RigUncertainty> uncertainty;  // when a calibration measured it

  // Throws gridscan::Error naming `what` when a part is missing or invalid.
  void validate(std::string_view what) const;
  // Throws gridscan::Error naming `what` and the field camera.width or camera.height when the
  // camera's resolution is not width x height (frames of another camera).
  void requireCameraSize(int width, int height, std::string_view what) const;
};

}  // namespace gridscan
