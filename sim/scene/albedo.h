// Albedo: a surface's diffuse reflectance, constant or a texture evaluated at the hit point's
// local (x, y) in the object frame (a planar projection along the object's z axis).
#pragma once

#include <Eigen/Core>
#include <variant>

namespace gridscan::sim {

// A printed checkerboard, centred on the local origin: cols x rows squares of `square` mm, the
// square at the (-x, -y) corner dark; outside the squares the paper is `light`. OpenCV finds its
// (cols-1) x (rows-1) inner corners.
struct Checkerboard {
  int cols = 9;
  int rows = 7;
  double square_mm = 15;
  double dark = 0.05;
  double light = 0.8;
  bool operator==(const Checkerboard&) const = default;
};

using Albedo = std::variant<double, Checkerboard>;

// Throws gridscan::Error naming `what` when an albedo lies outside [0, 1] or a board has no
// squares.
void validateAlbedo(const Albedo& albedo, const char* what);
double albedoAt(const Albedo& albedo, const Eigen::Vector3d& local_point);

}  // namespace gridscan::sim
