// The analytic sphere-in-front-of-a-plane scene, ray-cast exactly through a camera's ray table.
// It is the demo's subject and the truth for tests of point(u, v) and the grid algorithms.
//
// The scene lives in the world frame. The default camera sits at the world origin looking down +z
// (identity camera_to_world pose), so for it world and camera coordinates coincide; a second view
// is rendered by giving its camera_to_world pose, e.g. one from orbitPose().
#pragma once

#include <Eigen/Core>
#include <memory>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/depth_patch.h"
#include "pipeline/core/pose.h"

namespace gridscan::sim {

struct SphereOnPlane {
  Eigen::Vector3d sphere_centre{0.0, 0.0, 400.0};  // world frame, mm
  double sphere_radius = 40.0;
  // A finite rectangle in the plane z = plane_z, normal along z, centred on the z axis; its size
  // sets the acquisition ratio (about 0.65 for the default camera at the origin).
  double plane_z = 450.0;
  double plane_half_width = 70.0;
  double plane_half_height = 55.0;

  // Depth along a normalized ray (x, y, 1) of a camera at the world origin, or NaN when it misses
  // both.
  double depthAlong(double x, double y) const;
  // The same for a camera placed by `camera_to_world`: the depth (camera-frame z) of the nearest
  // hit along its ray (x, y, 1), or NaN.
  double depthAlong(const Pose& camera_to_world, double x, double y) const;
  // The outward unit normal of the surface at `world_point`, which must lie on it (the sphere's
  // when it is nearer the sphere than the plane).
  Eigen::Vector3d normalAt(const Eigen::Vector3d& world_point) const;
};

// A patch of `scene` seen by `camera` at the world origin, depth exact to float precision.
DepthPatch renderDepth(const SphereOnPlane& scene, std::shared_ptr<const CameraModel> camera);
// The same for a camera at `camera_to_world`, which becomes the patch's pose.
DepthPatch renderDepth(const SphereOnPlane& scene, std::shared_ptr<const CameraModel> camera,
                       const Pose& camera_to_world);

// The camera_to_world pose of a camera moved from the world origin by rotating it about `centre`
// by `axis_angle` (radians): it still looks at `centre` if it did before. Two views of a scene
// some degrees apart.
Pose orbitPose(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis_angle);

}  // namespace gridscan::sim
