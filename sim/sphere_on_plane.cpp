#include "sim/sphere_on_plane.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gridscan::sim {

double SphereOnPlane::depthAlong(double x, double y) const {
  return depthAlong(Pose::identity(), x, y);
}

double SphereOnPlane::depthAlong(const Pose& camera_to_world, double x, double y) const {
  // The world ray o + t * dir, dir = R * (x, y, 1): its point at t is t * (x, y, 1) in the camera
  // frame, so t is the depth.
  const Eigen::Vector3d& o = camera_to_world.translation;
  const Eigen::Vector3d dir = camera_to_world.rotation * Eigen::Vector3d(x, y, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double nearest = nan;
  // Sphere: |o + t * dir - c|^2 = r^2, nearest root.
  const Eigen::Vector3d oc = o - sphere_centre;
  const double a = dir.squaredNorm();
  const double b = 2.0 * dir.dot(oc);
  const double c = oc.squaredNorm() - sphere_radius * sphere_radius;
  const double disc = b * b - 4 * a * c;
  if (disc >= 0) {
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    if (t > 0) nearest = t;
  }
  // Plane z = plane_z, within the rectangle.
  if (dir.z() != 0) {
    const double t = (plane_z - o.z()) / dir.z();
    const Eigen::Vector3d p = o + t * dir;
    if (t > 0 && std::abs(p.x()) <= plane_half_width && std::abs(p.y()) <= plane_half_height &&
        !(t >= nearest))
      nearest = t;
  }
  return nearest;
}

Eigen::Vector3d SphereOnPlane::normalAt(const Eigen::Vector3d& p) const {
  const double to_sphere = std::abs((p - sphere_centre).norm() - sphere_radius);
  const double to_plane = std::abs(p.z() - plane_z);
  if (to_sphere < to_plane) return (p - sphere_centre).normalized();
  return {0.0, 0.0, -1.0};  // the side the cameras see
}

DepthPatch renderDepth(const SphereOnPlane& scene, std::shared_ptr<const CameraModel> camera) {
  return renderDepth(scene, std::move(camera), Pose::identity());
}

DepthPatch renderDepth(const SphereOnPlane& scene, std::shared_ptr<const CameraModel> camera,
                       const Pose& camera_to_world) {
  DepthPatch patch(std::move(camera));
  patch.setPose(camera_to_world);
  const CameraModel& cam = patch.camera();
  for (int v = 0; v < patch.height(); ++v) {
    float* depth = patch.depth().row(v);
    const float* rx = cam.rayX().row(v);
    const float* ry = cam.rayY().row(v);
    for (int u = 0; u < patch.width(); ++u)
      depth[u] = float(scene.depthAlong(camera_to_world, rx[u], ry[u]));
  }
  return patch;
}

Pose orbitPose(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis_angle) {
  const Pose turn = Pose::fromAxisAngle(axis_angle, Eigen::Vector3d::Zero());
  return Pose{Eigen::Matrix3d::Identity(), centre} * turn *
         Pose{Eigen::Matrix3d::Identity(), -centre};
}

}  // namespace gridscan::sim
