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
  // The last model asked for, held so that a reader of one patch at a time (a client's get, a
  // stream subscriber, a file reader) does not build the same ray table again for every patch once
  // the previous patch is gone (~200 ms at 1280x1024).
  static std::shared_ptr<const CameraModel> last;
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
    if (auto model = found->second.lock()) return last = model;
  // The last model is dropped before the new one is built, so at most one table is held for
  // nothing.
  last.reset();
  std::erase_if(models, [](const auto& entry) { return entry.second.expired(); });
  auto model = std::make_shared<const CameraModel>(in);
  models[key] = model;
  return last = model;
}

}  // namespace gridscan
