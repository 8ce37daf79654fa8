// CameraIntrinsics: the pinhole plus Brown-Conrady lens model in OpenCV's convention
// (k1 k2 p1 p2 k3), so every number can be cross-checked with cv::projectPoints.
// Coordinates: pixel (u, v) with pixel centres at integers; camera frame x right, y down, z
// forward. "Normalized" coordinates are (x/z, y/z) before distortion; "distorted" ones after.
#pragma once

#include <Eigen/Core>
#include <string_view>

namespace gridscan {

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool operator==(const Distortion&) const = default;
  bool isZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

struct CameraIntrinsics {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion distortion;

  bool operator==(const CameraIntrinsics&) const = default;

  // Throws gridscan::Error naming `what` when a value is out of range or the distortion is not
  // invertible over the image (its Jacobian determinant must stay positive).
  void validate(std::string_view what) const;

  // Normalized -> distorted normalized coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& normalized) const;
  // 2x2 Jacobian of distort() at `normalized`.
  Eigen::Matrix2d distortJacobian(const Eigen::Vector2d& normalized) const;
  // The exact inverse of distort(): Newton iteration to machine precision.
  Eigen::Vector2d undistort(const Eigen::Vector2d& distorted) const;

  // Camera-frame point (z > 0) -> pixel.
  Eigen::Vector2d project(const Eigen::Vector3d& point) const;
  // Pixel -> normalized (undistorted) coordinates: the ray (x, y, 1) through that pixel.
  Eigen::Vector2d normalizedFromPixel(const Eigen::Vector2d& pixel) const;
  // Pixel and depth (the z coordinate) -> camera-frame point.
  Eigen::Vector3d unproject(const Eigen::Vector2d& pixel, double depth) const;
  // Pixel -> where an ideal (distortion-free) camera with the same fx fy cx cy would see it.
  Eigen::Vector2d undistortPixel(const Eigen::Vector2d& pixel) const;
};

}  // namespace gridscan
