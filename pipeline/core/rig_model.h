// ProjectorModel and RigModel. The projector is modelled as an inverse camera with the same lens
// model; the rig is a camera, a projector and the rigid transform between them.
#pragma once

#include <memory>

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

struct RigModel {
  std::shared_ptr<const CameraModel> camera;
  ProjectorModel projector;
  Pose camera_to_projector;  // maps camera-frame points into the projector frame

  // Throws gridscan::Error naming `what` when a part is missing or invalid.
  void validate(std::string_view what) const;
};

}  // namespace gridscan
