// Scene: posed objects with albedos, and the camera poses of its views.
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "pipeline/core/pose.h"
#include "sim/scene/albedo.h"
#include "sim/scene/shapes.h"
#include "sim/scene/solid.h"
#include "sim/scene/triangle_mesh.h"

namespace gridscan::sim {

using Shape =
    std::variant<Plane, Sphere, Cylinder, Box, Solid, std::shared_ptr<const TriangleMesh>>;

struct Object {
  std::string name;
  Shape shape;
  Pose pose;  // object to world
  Albedo albedo = 0.8;
};

struct Scene {
  std::string name;  // the spec it was made from, e.g. "board:cols=9;rows=7"
  std::vector<Object> objects;
  std::vector<Pose> views;  // camera_to_world of each view; a named scene has at least one

  // views[index], or gridscan::Error naming the valid range.
  const Pose& view(int index) const;
};

}  // namespace gridscan::sim
