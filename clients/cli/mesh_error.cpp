#include "clients/cli/mesh_error.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "sim/ray_caster.h"

namespace gridscan::cli {

MeshError meshError(const PlyData& mesh, const sim::Scene& scene, double reach) {
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(),
                          b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);  // twice the area, so area-weighted
    for (const std::uint32_t v : f) normals[v] += n;
  }
  const sim::RayCaster caster(scene);
  // NaN for a vertex that is not measured.
  std::vector<double> distance(mesh.vertices.size(), NAN);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  {
    std::vector<std::jthread> workers;
    for (unsigned t = 0; t < threads; ++t)
      workers.emplace_back([&, t] {
        for (std::size_t i = t; i < mesh.vertices.size(); i += threads) {
          if (!(normals[i].norm() > 0)) continue;
          const Eigen::Vector3d n = normals[i].normalized();
          const Eigen::Vector3d p = mesh.vertices[i].cast<double>();
          const auto hit = caster.nearest(p + reach * n, -n, 0, 2 * reach);
          if (hit) distance[i] = std::abs(hit->t - reach);
        }
      });
  }
  MeshError e;
  e.vertices = mesh.vertices.size();
  std::vector<double> measured;
  double sum2 = 0;
  for (const double d : distance)
    if (!std::isnan(d)) measured.push_back(d), sum2 += d * d;
  e.measured = measured.size();
  if (measured.empty()) return e;
  std::sort(measured.begin(), measured.end());
  e.rms_um = 1000 * std::sqrt(sum2 / double(measured.size()));
  e.p99_um = 1000 * measured[std::min(measured.size() - 1, measured.size() * 99 / 100)];
  e.max_um = 1000 * measured.back();
  return e;
}

}  // namespace gridscan::cli
