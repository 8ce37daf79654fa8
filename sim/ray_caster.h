// RayCaster: nearest hits and shadow tests against a scene, in world coordinates. Analytic shapes
// are intersected exactly in double precision; triangle meshes go through one Embree BVH (float).
// Queries are const and safe from several threads at once.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "sim/scene/scene.h"

namespace gridscan::sim {

class RayCaster {
 public:
  struct Hit {
    double t;                // along the given direction, not normalised
    Eigen::Vector3d normal;  // unit, world frame, facing the ray's origin
    int object;              // index into the scene's objects
  };

  // Keeps no reference to `scene`. Throws gridscan::Error when Embree fails (e.g. out of memory)
  // or an object is invalid (albedo out of range, a mesh index out of range).
  explicit RayCaster(const Scene& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  std::optional<Hit> nearest(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                             double t_min, double t_max) const;
  // True when any surface crosses the ray in (t_min, t_max), or the origin is inside a solid.
  bool occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min,
                double t_max) const;

 private:
  struct Analytic;
  struct Embree;
  std::vector<Analytic> analytic_;
  std::unique_ptr<Embree> embree_;
};

}  // namespace gridscan::sim
