#include "bench/merge/mesh_accuracy.h"

#include <open3d/core/Tensor.h>
#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/t/geometry/RaycastingScene.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "bench/open3d_points.h"
#include "sim/ray_caster.h"

namespace gridscan::bench {
namespace {

constexpr double kReach = 1.0;  // mm either side of a vertex along its normal
// A triangle whose height is below this fraction of its longest edge counts as of no area: its
// points then lie within a millionth of that edge's length of it.
constexpr double kSliver = 1e-6;

Eigen::Vector3d vertex(const std::vector<float>& xyz, std::size_t i) {
  return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
}

}  // namespace

MeshAccuracy meshAccuracy(const std::vector<float>& vertices,
                          const std::vector<std::uint32_t>& faces, const std::vector<float>& truth,
                          const sim::Scene& scene) {
  const std::size_t n = vertices.size() / 3;
  if (faces.empty()) throw std::invalid_argument("meshAccuracy: the mesh has no faces");
  std::vector<Eigen::Vector3d> normal(n, Eigen::Vector3d::Zero());
  std::vector<double> area(n, 0);
  for (std::size_t f = 0; f < faces.size(); f += 3) {
    if (std::max({faces[f], faces[f + 1], faces[f + 2]}) >= n)
      throw std::invalid_argument("meshAccuracy: face " + std::to_string(f / 3) +
                                  " has a vertex index past the " + std::to_string(n) +
                                  " vertices");
    const Eigen::Vector3d a = vertex(vertices, faces[f]), b = vertex(vertices, faces[f + 1]),
                          c = vertex(vertices, faces[f + 2]);
    const Eigen::Vector3d twice_area = (b - a).cross(c - a);
    for (std::size_t k = 0; k < 3; ++k) {
      normal[faces[f + k]] += twice_area;
      area[faces[f + k]] += twice_area.norm() / 6;
    }
  }

  // Mesh to truth.
  const open3d::geometry::PointCloud truth_cloud(toEigen(truth));
  const open3d::geometry::KDTreeFlann truth_tree(truth_cloud);
  const sim::RayCaster caster(scene);
  std::vector<double> distance(n, -1);  // -1: a vertex of no face
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  {
    std::vector<std::jthread> workers;
    for (unsigned t = 0; t < threads; ++t)
      workers.emplace_back([&, t] {
        std::vector<int> index(1);
        std::vector<double> d2(1);
        for (std::size_t i = t; i < n; i += threads) {
          if (!(area[i] > 0)) continue;
          const Eigen::Vector3d p = vertex(vertices, i);
          truth_tree.SearchKNN(p, 1, index, d2);
          double d = std::sqrt(d2[0]);
          if (normal[i].norm() > 0) {
            const Eigen::Vector3d m = normal[i].normalized();
            if (const auto hit = caster.nearest(p + kReach * m, -m, 0, 2 * kReach))
              d = std::min(d, std::abs(hit->t - kReach));
          }
          distance[i] = d;
        }
      });
  }
  MeshAccuracy a;
  double weighted = 0, total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (distance[i] < 0) continue;
    weighted += area[i] * distance[i];
    total += area[i];
    a.to_truth_max_um = std::max(a.to_truth_max_um, 1000 * distance[i]);
  }
  a.to_truth_mean_um = 1000 * weighted / total;

  // Truth to mesh. Triangles of no area (marching cubes makes some) are left out: they add no
  // point that their neighbours lack, and RaycastingScene's closest-point test divides by their
  // area (an assertion in Open3D's build).
  std::vector<std::uint32_t> kept;
  for (std::size_t f = 0; f < faces.size(); f += 3) {
    const Eigen::Vector3d a = vertex(vertices, faces[f]), b = vertex(vertices, faces[f + 1]),
                          c = vertex(vertices, faces[f + 2]);
    const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    if ((b - a).cross(c - a).norm() > kSliver * longest2)
      kept.insert(kept.end(), {faces[f], faces[f + 1], faces[f + 2]});
  }
  open3d::t::geometry::RaycastingScene mesh_scene;
  mesh_scene.AddTriangles(
      open3d::core::Tensor(vertices, {std::int64_t(n), 3}, open3d::core::Float32),
      open3d::core::Tensor(kept, {std::int64_t(kept.size() / 3), 3}, open3d::core::UInt32));
  const open3d::core::Tensor d = mesh_scene.ComputeDistance(
      open3d::core::Tensor(truth, {std::int64_t(truth.size() / 3), 3}, open3d::core::Float32));
  const float* from = d.GetDataPtr<float>();
  double sum = 0;
  for (std::int64_t i = 0; i < d.NumElements(); ++i) {
    sum += from[i];
    a.from_truth_max_um = std::max(a.from_truth_max_um, 1000.0 * from[i]);
  }
  a.from_truth_mean_um = 1000 * sum / double(d.NumElements());
  return a;
}

}  // namespace gridscan::bench
