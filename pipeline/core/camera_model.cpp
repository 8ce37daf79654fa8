#include "pipeline/core/camera_model.h"

#include <map>
#include <mutex>
#include <tuple>

namespace gridscan {
namespace {

const CameraIntrinsics& validated(const CameraIntrinsics& intrinsics) {
  intrinsics.validate("camera model");
  return intrinsics;
}

}  // namespace

CameraModel::CameraModel(const CameraIntrinsics& intrinsics)
    : intrinsics_(validated(intrinsics)),
      ray_x_(intrinsics.width, intrinsics.height),
      ray_y_(intrinsics.width, intrinsics.height) {
  for (int v = 0; v < height(); ++v) {
    float* rx = ray_x_.row(v);
    float* ry = ray_y_.row(v);
    for (int u = 0; u < width(); ++u) {
      const Eigen::Vector2d n = intrinsics_.normalizedFromPixel({u, v});
      rx[u] = float(n.x());
      ry[u] = float(n.y());
    }
  }
}

std::shared_ptr<const CameraModel> CameraModel::shared(const CameraIntrinsics& in) {
  using Key =
      std::tuple<int, int, double, double, double, double, double, double, double, double, double>;
  static std::mutex mutex;
  static std::map<Key, std::weak_ptr<const CameraModel>> models;
  const Key key{in.width,
                in.height,
                in.fx,
                in.fy,
                in.cx,
                in.cy,
                in.distortion.k1,
                in.distortion.k2,
                in.distortion.p1,
                in.distortion.p2,
                in.distortion.k3};
  std::lock_guard lock(mutex);
  if (auto found = models.find(key); found != models.end())
    if (auto model = found->second.lock()) return model;
  std::erase_if(models, [](const auto& entry) { return entry.second.expired(); });
  auto model = std::make_shared<const CameraModel>(in);
  models[key] = model;
  return model;
}

}  // namespace gridscan
