#include "pipeline/core/depth_patch.h"

#include <limits>

#include "pipeline/core/error.h"

namespace gridscan {
namespace {

void requireSize(const char* what, int width, int height, int want_width, int want_height) {
  if (width != want_width || height != want_height)
    throw Error(std::string("depth patch: ") + what + " grid is " + std::to_string(width) + "x" +
                std::to_string(height) + " but the camera is " + std::to_string(want_width) + "x" +
                std::to_string(want_height));
}

const std::shared_ptr<const CameraModel>& nonNull(const std::shared_ptr<const CameraModel>& c) {
  if (!c) throw Error("depth patch: no camera model given");
  return c;
}

}  // namespace

DepthPatch::DepthPatch(std::shared_ptr<const CameraModel> camera)
    : camera_(nonNull(camera)),
      depth_(camera_->width(), camera_->height(), std::numeric_limits<float>::quiet_NaN()) {}

DepthPatch::DepthPatch(std::shared_ptr<const CameraModel> camera, Grid<float> depth)
    : camera_(nonNull(camera)), depth_(std::move(depth)) {
  requireSize("depth", depth_.width(), depth_.height(), camera_->width(), camera_->height());
}

void DepthPatch::setConfidence(Grid<float> confidence) {
  requireSize("confidence", confidence.width(), confidence.height(), width(), height());
  confidence_ = std::move(confidence);
}

void DepthPatch::setTexture(Grid<float> texture) {
  requireSize("texture", texture.width(), texture.height(), width(), height());
  texture_ = std::move(texture);
}

std::size_t DepthPatch::validCount() const {
  const float* d = depth_.data();
  std::size_t count = 0;
  for (std::size_t i = 0, n = depth_.size(); i < n; ++i) count += !std::isnan(d[i]);
  return count;
}

double DepthPatch::acquisitionRatio() const {
  return depth_.size() ? double(validCount()) / double(depth_.size()) : 0.0;
}

}  // namespace gridscan
