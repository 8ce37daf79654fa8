// Open3D peer of bench suite `merge`.
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include "bench/merge/peers.h"
#include "bench/open3d_points.h"
#include "bench/timing.h"

namespace gridscan::bench {

double open3dPointToPlane(const std::vector<float>& source, const std::vector<float>& target,
                          double max_distance, const Matrix4& init, int reps, Matrix4& result,
                          int& threads) {
  const open3d::geometry::PointCloud source_cloud(toEigen(source));
  open3d::geometry::PointCloud target_cloud(toEigen(target));
  target_cloud.EstimateNormals();
  threads = openmpThreads();
  Eigen::Matrix4d start;
  for (int i = 0; i < 16; ++i) start(i / 4, i % 4) = init[std::size_t(i)];
  open3d::pipelines::registration::RegistrationResult out;
  const double ms = medianMs(reps, [&] {
    out = open3d::pipelines::registration::RegistrationICP(
        source_cloud, target_cloud, max_distance, start,
        open3d::pipelines::registration::TransformationEstimationPointToPlane());
  });
  for (int i = 0; i < 16; ++i) result[std::size_t(i)] = out.transformation_(i / 4, i % 4);
  return ms;
}

}  // namespace gridscan::bench
