// The paper's three grid data structures (section 3), beside DepthPatch, behind one read interface
// (the GridSurface concept) so algorithms and benchmarks run unchanged on each:
//   PointArray    3 doubles per pixel, NaN where no point          (paper 3.1, 24 B/pixel)
//   PointerArray  an index grid plus a vector of the valid points  (paper 3.2, 4 + 24e B/pixel)
//   DepthArray    one double depth per pixel, rays from the camera (paper 3.3, 8 B/pixel)
//   DepthPatch    one float depth per pixel, rays from the camera  (gridscan, 4 B/pixel)
// All borrow the CameraModel (shared, never copied) for projection and rays.
#pragma once

#include <Eigen/Core>
#include <array>
#include <concepts>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"

namespace gridscan {

template <typename S>
concept GridSurface = requires(const S& s, int u, int v) {
  typename S::Scalar;
  { s.width() } -> std::convertible_to<int>;
  { s.height() } -> std::convertible_to<int>;
  { s.valid(u, v) } -> std::same_as<bool>;
  { s.point(u, v) } -> std::convertible_to<Eigen::Matrix<typename S::Scalar, 3, 1>>;
  { s.camera() } -> std::same_as<const CameraModel&>;
};

class PointArray {
 public:
  using Scalar = double;
  explicit PointArray(const DepthPatch& patch)
      : camera_(patch.cameraPtr()), points_(patch.width(), patch.height()) {
    for (int v = 0; v < patch.height(); ++v)
      for (int u = 0; u < patch.width(); ++u) {
        const Eigen::Vector3d p = patch.point(u, v).cast<double>();
        points_(u, v) = {p.x(), p.y(), p.z()};
      }
  }
  int width() const { return points_.width(); }
  int height() const { return points_.height(); }
  const CameraModel& camera() const { return *camera_; }
  bool valid(int u, int v) const { return points_(u, v)[2] == points_(u, v)[2]; }
  Eigen::Vector3d point(int u, int v) const {
    const auto& p = points_(u, v);
    return {p[0], p[1], p[2]};
  }

 private:
  std::shared_ptr<const CameraModel> camera_;
  Grid<std::array<double, 3>> points_;
};

class PointerArray {
 public:
  using Scalar = double;
  static constexpr std::int32_t kNone = -1;  // the paper's NULL pointer
  explicit PointerArray(const DepthPatch& patch)
      : camera_(patch.cameraPtr()), index_(patch.width(), patch.height(), kNone) {
    points_.reserve(patch.validCount());
    for (int v = 0; v < patch.height(); ++v)
      for (int u = 0; u < patch.width(); ++u)
        if (patch.valid(u, v)) {
          const Eigen::Vector3d p = patch.point(u, v).cast<double>();
          index_(u, v) = std::int32_t(points_.size());
          points_.push_back({p.x(), p.y(), p.z()});
        }
  }
  int width() const { return index_.width(); }
  int height() const { return index_.height(); }
  const CameraModel& camera() const { return *camera_; }
  bool valid(int u, int v) const { return index_(u, v) != kNone; }
  Eigen::Vector3d point(int u, int v) const {
    const std::int32_t i = index_(u, v);
    if (i == kNone) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    const auto& p = points_[std::size_t(i)];
    return {p[0], p[1], p[2]};
  }
  std::size_t pointCount() const { return points_.size(); }

 private:
  std::shared_ptr<const CameraModel> camera_;
  Grid<std::int32_t> index_;
  std::vector<std::array<double, 3>> points_;
};

class DepthArray {
 public:
  using Scalar = double;
  explicit DepthArray(const DepthPatch& patch)
      : camera_(patch.cameraPtr()), depth_(patch.width(), patch.height()) {
    for (std::size_t i = 0; i < depth_.size(); ++i) depth_[i] = patch.depth()[i];
  }
  int width() const { return depth_.width(); }
  int height() const { return depth_.height(); }
  const CameraModel& camera() const { return *camera_; }
  bool valid(int u, int v) const { return depth_(u, v) == depth_(u, v); }
  Eigen::Vector3d point(int u, int v) const {
    const double d = depth_(u, v);
    return {camera_->rayX()(u, v) * d, camera_->rayY()(u, v) * d, d};
  }

 private:
  std::shared_ptr<const CameraModel> camera_;
  Grid<double> depth_;
};

static_assert(GridSurface<PointArray>);
static_assert(GridSurface<PointerArray>);
static_assert(GridSurface<DepthArray>);
static_assert(GridSurface<DepthPatch>);

}  // namespace gridscan
