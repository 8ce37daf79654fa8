#include "sim/scene/solid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gridscan::sim {
namespace {

// A piece's span in the solid's frame: its shape's span, narrowed by its half-spaces.
std::optional<Span> pieceSpan(const SolidPiece& piece, const Eigen::Vector3d& o,
                              const Eigen::Vector3d& d) {
  const Eigen::Matrix3d& r = piece.pose.rotation;
  const Eigen::Vector3d lo = r.transpose() * (o - piece.pose.translation);
  const Eigen::Vector3d ld = r.transpose() * d;
  std::optional<Span> span =
      std::visit([&](const auto& shape) { return raySpan(shape, lo, ld); }, piece.shape);
  if (!span) return std::nullopt;
  for (const HalfSpace& h : piece.clip) {
    const double along = h.normal.dot(ld), room = h.offset - h.normal.dot(lo);
    if (along == 0) {
      if (room < 0) return std::nullopt;
    } else if (along > 0) {
      if (room / along < span->t_out) span->t_out = room / along, span->normal_out = h.normal;
    } else if (room / along > span->t_in) {
      span->t_in = room / along, span->normal_in = h.normal;
    }
    if (span->t_in > span->t_out) return std::nullopt;
  }
  span->normal_in = r * span->normal_in;
  span->normal_out = r * span->normal_out;
  return span;
}

double boundingRadius(const std::variant<Box, Cylinder, Sphere>& shape) {
  if (const auto* b = std::get_if<Box>(&shape)) return b->half_size.norm();
  if (const auto* c = std::get_if<Cylinder>(&shape)) return std::hypot(c->radius, c->half_length);
  return std::get<Sphere>(shape).radius;
}

struct Event {
  double t;
  int add_delta, cut_delta;
  Eigen::Vector3d normal;  // the outward normal of the material if this event enters it
};

}  // namespace

std::pair<Eigen::Vector3d, double> boundingSphere(const Solid& solid) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const SolidPiece& piece : solid.add) {
    const double radius = boundingRadius(piece.shape);
    lo = lo.cwiseMin(piece.pose.translation - Eigen::Vector3d::Constant(radius));
    hi = hi.cwiseMax(piece.pose.translation + Eigen::Vector3d::Constant(radius));
  }
  return {0.5 * (lo + hi), 0.5 * (hi - lo).norm()};
}

std::optional<SolidHit> rayHit(const Solid& solid, const Eigen::Vector3d& o,
                               const Eigen::Vector3d& d, double t_min, double t_max) {
  // Reused per thread: this runs once per ray, and allocating there would dominate.
  thread_local std::vector<Event> events;
  events.clear();
  int add_inside = 0, cut_inside = 0;  // pieces containing the point at t_min
  auto collect = [&](const std::vector<SolidPiece>& pieces, bool cut) {
    for (const SolidPiece& piece : pieces) {
      const std::optional<Span> span = pieceSpan(piece, o, d);
      if (!span || span->t_out <= t_min || span->t_in >= t_max) continue;
      const int a = cut ? 0 : 1, c = cut ? 1 : 0;
      if (span->t_in <= t_min) {
        add_inside += a, cut_inside += c;
      } else {
        events.push_back({span->t_in, a, c, span->normal_in});
      }
      // Leaving a cut re-enters material, whose surface faces into the cut.
      if (span->t_out < t_max) events.push_back({span->t_out, -a, -c, -span->normal_out});
    }
  };
  collect(solid.add, false);
  collect(solid.cut, true);
  if (add_inside > 0 && cut_inside == 0) return SolidHit{t_min, Eigen::Vector3d::Zero()};
  std::sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  // Events at one t (a cut flush with a face) are applied together before testing.
  for (std::size_t i = 0; i < events.size();) {
    const double t = events[i].t;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (; i < events.size() && events[i].t == t; ++i) {
      add_inside += events[i].add_delta;
      cut_inside += events[i].cut_delta;
      if (events[i].add_delta > 0 || events[i].cut_delta < 0) normal = events[i].normal;
    }
    if (add_inside > 0 && cut_inside == 0) return SolidHit{t, normal};
  }
  return std::nullopt;
}

}  // namespace gridscan::sim
