#include "calib/projector_corners.h"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

namespace gridscan::calib {
namespace {

std::string format(const char* pattern, double a, double b) {
  char text[160];
  std::snprintf(text, sizeof text, pattern, a, b);
  return text;
}

ProjectorCorner fitCorner(const Grid<float>& pu, const Grid<float>& pv, const Eigen::Vector2d& c,
                          const ProjectorCornerOptions& o) {
  ProjectorCorner out;
  const int u0 = int(std::lround(c.x())), v0 = int(std::lround(c.y()));
  const int r = o.radius;
  if (u0 - r < 0 || v0 - r < 0 || u0 + r >= pu.width() || v0 + r >= pu.height()) {
    out.rejected = "its neighbourhood leaves the image";
    return out;
  }
  std::vector<Eigen::Vector3d> rows;
  std::vector<Eigen::Vector2d> values;
  for (int v = v0 - r; v <= v0 + r; ++v)
    for (int u = u0 - r; u <= u0 + r; ++u) {
      const float a = pu(u, v), b = pv(u, v);
      if (std::isnan(a) || std::isnan(b)) continue;
      rows.emplace_back(1, u - c.x(), v - c.y());
      values.emplace_back(a, b);
    }
  const int total = (2 * r + 1) * (2 * r + 1);
  out.pixels = int(rows.size());
  if (out.pixels < o.min_valid_fraction * total) {
    out.rejected = format("only %.0f%% of its neighbourhood decoded (needs %.0f%%)",
                          100.0 * out.pixels / total, 100 * o.min_valid_fraction);
    return out;
  }
  Eigen::MatrixXd a(out.pixels, 3), b(out.pixels, 2);
  for (int i = 0; i < out.pixels; ++i)
    a.row(i) = rows[std::size_t(i)], b.row(i) = values[std::size_t(i)];
  const Eigen::MatrixXd x = a.colPivHouseholderQr().solve(b);
  const Eigen::MatrixXd residual = a * x - b;
  out.fit_rms = std::sqrt(residual.squaredNorm() / (2.0 * out.pixels));
  if (!(out.fit_rms <= o.max_fit_rms)) {
    out.rejected = format("projector coordinates fit a plane to %.3g px RMS (limit %.3g px)",
                          out.fit_rms, o.max_fit_rms);
    return out;
  }
  out.projector = {x(0, 0), x(0, 1)};
  out.valid = true;
  return out;
}

}  // namespace

std::vector<ProjectorCorner> projectorCorners(const Grid<float>& projector_u,
                                              const Grid<float>& projector_v,
                                              const std::vector<Eigen::Vector2d>& camera_corners,
                                              const ProjectorCornerOptions& options) {
  std::vector<ProjectorCorner> out;
  out.reserve(camera_corners.size());
  for (const Eigen::Vector2d& c : camera_corners)
    out.push_back(fitCorner(projector_u, projector_v, c, options));
  return out;
}

}  // namespace gridscan::calib
