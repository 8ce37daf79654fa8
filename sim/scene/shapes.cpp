#include "sim/scene/shapes.h"

#include <cmath>
#include <limits>
#include <utility>

namespace gridscan::sim {
namespace {

// The roots of a t^2 + b t + c = 0 in ascending order, computed without cancellation.
std::optional<std::pair<double, double>> quadraticRoots(double a, double b, double c) {
  const double disc = b * b - 4 * a * c;
  if (disc < 0 || a == 0) return std::nullopt;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double t0 = q / a, t1 = q != 0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return std::pair{t0, t1};
}

}  // namespace

std::optional<Span> raySpan(const Sphere& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const auto roots =
      quadraticRoots(d.squaredNorm(), 2 * o.dot(d), o.squaredNorm() - s.radius * s.radius);
  if (!roots) return std::nullopt;
  const auto [t0, t1] = *roots;
  return Span{t0, t1, (o + t0 * d) / s.radius, (o + t1 * d) / s.radius};
}

std::optional<Span> raySpan(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Span span{-kInf, kInf, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  // The side: x^2 + y^2 = r^2.
  const double a = d.x() * d.x() + d.y() * d.y();
  const double radial = o.x() * o.x() + o.y() * o.y() - c.radius * c.radius;
  if (a == 0) {
    if (radial > 0) return std::nullopt;  // parallel to the axis and outside
  } else {
    const auto roots = quadraticRoots(a, 2 * (o.x() * d.x() + o.y() * d.y()), radial);
    if (!roots) return std::nullopt;
    span.t_in = roots->first;
    span.t_out = roots->second;
    const Eigen::Vector3d p_in = o + span.t_in * d, p_out = o + span.t_out * d;
    span.normal_in = Eigen::Vector3d(p_in.x(), p_in.y(), 0) / c.radius;
    span.normal_out = Eigen::Vector3d(p_out.x(), p_out.y(), 0) / c.radius;
  }
  // The caps: |z| <= half_length.
  if (d.z() == 0) {
    if (std::abs(o.z()) > c.half_length) return std::nullopt;
  } else {
    double z0 = (-c.half_length - o.z()) / d.z(), z1 = (c.half_length - o.z()) / d.z();
    Eigen::Vector3d n0(0, 0, -1), n1(0, 0, 1);
    if (z0 > z1) std::swap(z0, z1), std::swap(n0, n1);
    if (z0 > span.t_in) span.t_in = z0, span.normal_in = n0;
    if (z1 < span.t_out) span.t_out = z1, span.normal_out = n1;
  }
  if (span.t_in > span.t_out) return std::nullopt;
  return span;
}

std::optional<Span> raySpan(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Span span{-kInf, kInf, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (int axis = 0; axis < 3; ++axis) {
    const double h = b.half_size[axis];
    if (d[axis] == 0) {
      if (std::abs(o[axis]) > h) return std::nullopt;
      continue;
    }
    double t0 = (-h - o[axis]) / d[axis], t1 = (h - o[axis]) / d[axis];
    Eigen::Vector3d n0 = -Eigen::Vector3d::Unit(axis), n1 = Eigen::Vector3d::Unit(axis);
    if (t0 > t1) std::swap(t0, t1), std::swap(n0, n1);
    if (t0 > span.t_in) span.t_in = t0, span.normal_in = n0;
    if (t1 < span.t_out) span.t_out = t1, span.normal_out = n1;
  }
  if (span.t_in > span.t_out) return std::nullopt;
  return span;
}

std::optional<double> rayHit(const Plane& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                             double t_min, double t_max) {
  if (d.z() == 0) return std::nullopt;
  const double t = -o.z() / d.z();
  if (!(t > t_min && t < t_max)) return std::nullopt;
  const Eigen::Vector3d hit = o + t * d;
  if (std::abs(hit.x()) > p.half_width || std::abs(hit.y()) > p.half_height) return std::nullopt;
  return t;
}

}  // namespace gridscan::sim
