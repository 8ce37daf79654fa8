// DepthPatch: one view's measurement as the paper's depth array. Depth is the z coordinate in the
// camera frame (mm), float32, NaN where the pixel made no point; the point is ray(u, v) * depth
// with the ray from the shared CameraModel. Confidence (fringe modulation) and texture (mean
// intensity) are optional grids of the same size.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/pose.h"

namespace gridscan {

struct PatchMetadata {
  std::uint64_t patch_id = 0;
  std::uint64_t scan_id = 0;
  std::uint32_t view = 0;
  std::int64_t timestamp_ns = 0;  // acquisition start, Unix epoch
  double exposure_us = 0;
  std::string pattern;  // the PatternSequence that produced it, in its text form
  bool operator==(const PatchMetadata&) const = default;
};

class DepthPatch {
 public:
  using Scalar = float;

  // A patch with no points yet (all NaN). `camera` must not be null.
  explicit DepthPatch(std::shared_ptr<const CameraModel> camera);
  // Takes `depth`, which must match the camera's size (throws gridscan::Error otherwise).
  DepthPatch(std::shared_ptr<const CameraModel> camera, Grid<float> depth);

  int width() const { return depth_.width(); }
  int height() const { return depth_.height(); }
  const CameraModel& camera() const { return *camera_; }
  const std::shared_ptr<const CameraModel>& cameraPtr() const { return camera_; }

  Grid<float>& depth() { return depth_; }
  const Grid<float>& depth() const { return depth_; }

  bool hasConfidence() const { return confidence_.has_value(); }
  bool hasTexture() const { return texture_.has_value(); }
  const Grid<float>* confidence() const { return confidence_ ? &*confidence_ : nullptr; }
  const Grid<float>* texture() const { return texture_ ? &*texture_ : nullptr; }
  Grid<float>* confidence() { return confidence_ ? &*confidence_ : nullptr; }
  Grid<float>* texture() { return texture_ ? &*texture_ : nullptr; }
  // Each must match the patch size (throws gridscan::Error otherwise).
  void setConfidence(Grid<float> confidence);
  void setTexture(Grid<float> texture);
  void clearConfidence() { confidence_.reset(); }
  void clearTexture() { texture_.reset(); }

  const Pose& pose() const { return pose_; }  // camera_to_world
  void setPose(const Pose& camera_to_world) { pose_ = camera_to_world; }
  const PatchMetadata& metadata() const { return metadata_; }
  PatchMetadata& metadata() { return metadata_; }

  bool valid(int u, int v) const { return !std::isnan(depth_(u, v)); }
  // Camera-frame point of pixel (u, v); NaN components where the pixel is invalid.
  Eigen::Vector3f point(int u, int v) const { return camera_->ray(u, v) * depth_(u, v); }
  // World-frame point, through the pose.
  Eigen::Vector3d worldPoint(int u, int v) const { return pose_ * point(u, v).cast<double>(); }

  std::size_t validCount() const;
  // The paper's e: valid points over sensor pixels.
  double acquisitionRatio() const;

 private:
  std::shared_ptr<const CameraModel> camera_;
  Grid<float> depth_;
  std::optional<Grid<float>> confidence_;
  std::optional<Grid<float>> texture_;
  Pose pose_;
  PatchMetadata metadata_;
};

}  // namespace gridscan
