// Open3D peer of bench suite `merge`.
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include <cstdlib>
#include <string>
#include <thread>

#include "bench/merge/peers.h"
#include "bench/timing.h"

namespace gridscan::bench {
namespace {

std::vector<Eigen::Vector3d> toEigen(const std::vector<float>& xyz) {
  std::vector<Eigen::Vector3d> out(xyz.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  return out;
}

}  // namespace

double open3dPointToPlane(const std::vector<float>& source, const std::vector<float>& target,
                          double max_distance, const Matrix4& init, int reps, Matrix4& result,
                          int& threads) {
  const open3d::geometry::PointCloud source_cloud(toEigen(source));
  open3d::geometry::PointCloud target_cloud(toEigen(target));
  target_cloud.EstimateNormals();
  // The threads OpenMP starts by default: OMP_NUM_THREADS, else one per hardware thread.
  const char* env = std::getenv("OMP_NUM_THREADS");
  threads = env ? std::stoi(env) : int(std::thread::hardware_concurrency());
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
