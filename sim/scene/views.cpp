#include "sim/scene/views.h"

#include <Eigen/Geometry>
#include <numbers>

namespace gridscan::sim {
namespace {

// The rotation by `angle` about the line through `centre` along `axis`.
Pose rotationAbout(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double angle) {
  Pose turn;
  turn.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  turn.translation = centre - turn.rotation * centre;
  return turn;
}

}  // namespace

Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  Pose camera_to_world;
  camera_to_world.rotation << x, z.cross(x), z;
  camera_to_world.translation = eye;
  return camera_to_world;
}

std::vector<Pose> turntable(const Pose& first, const Eigen::Vector3d& centre,
                            const Eigen::Vector3d& axis, int n) {
  std::vector<Pose> views;
  for (int i = 0; i < n; ++i)
    views.push_back(rotationAbout(centre, axis, 2 * std::numbers::pi * i / n) * first);
  return views;
}

std::vector<Pose> arcViews(const Pose& first, const Eigen::Vector3d& centre,
                           const Eigen::Vector3d& axis, int n, double arc) {
  std::vector<Pose> views;
  for (int i = 0; i < n; ++i) {
    const double angle = n == 1 ? 0 : arc * (double(i) / (n - 1) - 0.5);
    views.push_back(rotationAbout(centre, axis, angle) * first);
  }
  return views;
}

}  // namespace gridscan::sim
