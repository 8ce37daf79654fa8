// Open3D peers of bench suite `grid`.
#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>

#include <thread>

#include "bench/grid/peers.h"
#include "bench/open3d_points.h"
#include "bench/timing.h"

namespace gridscan::bench {

double open3dEstimateNormals(const std::vector<float>& points, int reps,
                             std::vector<float>& normals, int& threads) {
  open3d::geometry::PointCloud cloud(toEigen(points));
  threads = openmpThreads();
  const double ms = medianMs(reps, [&] {
    cloud.normals_.clear();  // else it aligns to the previous run's normals
    cloud.EstimateNormals();
  });
  normals.resize(3 * cloud.normals_.size());
  for (std::size_t i = 0; i < cloud.normals_.size(); ++i)
    for (int k = 0; k < 3; ++k) normals[3 * i + std::size_t(k)] = float(cloud.normals_[i][k]);
  return ms;
}

double open3dKdTreeNearest(const std::vector<float>& points, const std::vector<float>& queries,
                           int threads, int reps, std::vector<std::int32_t>& index,
                           std::vector<float>& distance) {
  const open3d::geometry::PointCloud cloud(toEigen(points));
  const std::vector<Eigen::Vector3d> q = toEigen(queries);
  index.assign(q.size(), -1);
  distance.assign(q.size(), 0.0f);
  return medianMs(reps, [&] {
    const open3d::geometry::KDTreeFlann tree(cloud);
    auto run = [&](std::size_t begin, std::size_t end) {
      std::vector<int> found(1);
      std::vector<double> d2(1);
      for (std::size_t i = begin; i < end; ++i)
        if (tree.SearchKNN(q[i], 1, found, d2) > 0) {
          index[i] = found[0];
          distance[i] = float(std::sqrt(d2[0]));
        }
    };
    std::vector<std::jthread> workers;
    for (int t = 1; t < threads; ++t)
      workers.emplace_back(run, q.size() * std::size_t(t) / std::size_t(threads),
                           q.size() * std::size_t(t + 1) / std::size_t(threads));
    run(0, q.size() / std::size_t(threads));
  });
}

}  // namespace gridscan::bench
