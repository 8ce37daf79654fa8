// The analytic shapes, each in its own local frame (the object's pose places it in the world).
// Their ray intersections are exact in double precision, so depth truth is the analytic surface.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>

namespace gridscan::sim {

// The rectangle |x| <= half_width, |y| <= half_height of the plane z = 0; infinite by default.
// Two-sided.
struct Plane {
  double half_width = std::numeric_limits<double>::infinity();
  double half_height = std::numeric_limits<double>::infinity();
};

struct Sphere {
  double radius = 1;
};

// About the z axis, |z| <= half_length, with flat caps.
struct Cylinder {
  double radius = 1;
  double half_length = 1;
};

struct Box {
  Eigen::Vector3d half_size{1, 1, 1};
};

// Where a ray (origin + t * direction) enters and leaves a convex shape, with the outward normals
// there. t_in may be negative when the origin is inside.
struct Span {
  double t_in, t_out;
  Eigen::Vector3d normal_in, normal_out;
};

// The ray's span through each convex shape, or none when it misses.
std::optional<Span> raySpan(const Sphere& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d);
std::optional<Span> raySpan(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d);
std::optional<Span> raySpan(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d);

// The nearest t in (t_min, t_max) where the ray meets the plane's rectangle; the normal is +z.
std::optional<double> rayHit(const Plane& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                             double t_min, double t_max);

}  // namespace gridscan::sim
