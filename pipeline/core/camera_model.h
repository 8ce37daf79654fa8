// CameraModel: a validated CameraIntrinsics plus its ray table. The table holds, for every pixel,
// the undistorted ray (x/z, y/z, 1), so a patch point is ray * depth with no per-point lens maths.
// One CameraModel is shared (through shared_ptr<const CameraModel>) by every patch of that camera;
// CameraModel::shared() interns models so equal intrinsics give the same table.
#pragma once

#include <Eigen/Core>
#include <memory>

#include "pipeline/core/camera_intrinsics.h"
#include "pipeline/core/grid.h"

namespace gridscan {

class CameraModel {
 public:
  // Validates the intrinsics (throws gridscan::Error) and builds the ray table.
  explicit CameraModel(const CameraIntrinsics& intrinsics);
  CameraModel(const CameraModel&) = delete;
  CameraModel& operator=(const CameraModel&) = delete;

  // The one model for these intrinsics while any holder keeps it alive; the last model returned is
  // held too (one ray table, 10 MB at 1280x1024), so patches read one after another share it.
  static std::shared_ptr<const CameraModel> shared(const CameraIntrinsics& intrinsics);

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  int width() const { return intrinsics_.width; }
  int height() const { return intrinsics_.height; }

  Eigen::Vector2d project(const Eigen::Vector3d& point) const { return intrinsics_.project(point); }
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel, double depth) const {
    return intrinsics_.unproject(pixel, depth);
  }
  Eigen::Vector2d undistortPixel(const Eigen::Vector2d& pixel) const {
    return intrinsics_.undistortPixel(pixel);
  }

  // The ray table: normalized x and y of each pixel centre, float32, row-major.
  const Grid<float>& rayX() const { return ray_x_; }
  const Grid<float>& rayY() const { return ray_y_; }
  Eigen::Vector3f ray(int u, int v) const { return {ray_x_(u, v), ray_y_(u, v), 1.0f}; }
  std::size_t rayTableBytes() const { return ray_x_.bytes() + ray_y_.bytes(); }

 private:
  CameraIntrinsics intrinsics_;
  Grid<float> ray_x_;
  Grid<float> ray_y_;
};

}  // namespace gridscan
