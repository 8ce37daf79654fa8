// Solid: constructive solid geometry for machined parts. The union of the `add` pieces minus the
// union of the `cut` pieces; each piece is a convex shape (box, cylinder, sphere), placed by its
// pose in the solid's frame and optionally clipped by half-spaces (a chamfer is a box clipped by
// one). Intersecting a ray walks the pieces' entry and exit points in order, so holes, steps and
// chamfers are exact with sharp edges.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "pipeline/core/pose.h"
#include "sim/scene/shapes.h"

namespace gridscan::sim {

// The points x with normal . x <= offset, in the piece's frame; normal is a unit vector.
struct HalfSpace {
  Eigen::Vector3d normal;
  double offset = 0;
};

struct SolidPiece {
  std::variant<Box, Cylinder, Sphere> shape;
  Pose pose;  // piece to solid
  std::vector<HalfSpace> clip;
};

struct Solid {
  std::vector<SolidPiece> add;
  std::vector<SolidPiece> cut;
};

struct SolidHit {
  double t;
  Eigen::Vector3d normal;  // outward, in the solid's frame
};

// A sphere (centre, radius) in the solid's frame holding every `add` piece, for culling rays.
std::pair<Eigen::Vector3d, double> boundingSphere(const Solid& solid);

// The first point in (t_min, t_max) where the ray passes from outside the solid to inside, or
// t_min itself when the ray starts inside.
std::optional<SolidHit> rayHit(const Solid& solid, const Eigen::Vector3d& o,
                               const Eigen::Vector3d& d, double t_min, double t_max);

}  // namespace gridscan::sim
