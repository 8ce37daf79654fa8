// Open3D peer of bench suite `merge`.
#include <open3d/camera/PinholeCameraIntrinsic.h>
#include <open3d/geometry/Image.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/RGBDImage.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/integration/ScalableTSDFVolume.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "bench/merge/peers.h"
#include "bench/merge/process_memory.h"
#include "bench/open3d_points.h"
#include "bench/report.h"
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

namespace {

// The mesh in plain arrays, once the clock and the peak are read.
void takeMesh(const open3d::geometry::TriangleMesh& mesh, MeshRun& run) {
  for (const Eigen::Vector3d& v : mesh.vertices_)
    run.vertices.insert(run.vertices.end(), {float(v.x()), float(v.y()), float(v.z())});
  for (const Eigen::Vector3i& f : mesh.triangles_)
    run.faces.insert(run.faces.end(),
                     {std::uint32_t(f.x()), std::uint32_t(f.y()), std::uint32_t(f.z())});
}

}  // namespace

MeshRun open3dTsdf(std::vector<DepthView> views, const CameraIntrinsics& camera, double voxel_mm,
                   double truncation_mm) {
  if (!camera.distortion.isZero())
    throw std::invalid_argument(
        "open3dTsdf: the camera has lens distortion, Open3D's pinhole none");
  const open3d::camera::PinholeCameraIntrinsic intrinsic(camera.width, camera.height, camera.fx,
                                                         camera.fy, camera.cx, camera.cy);
  std::vector<open3d::geometry::RGBDImage> images(views.size());
  std::vector<Eigen::Matrix4d> extrinsics(views.size());
  for (std::size_t k = 0; k < views.size(); ++k) {
    open3d::geometry::Image& depth = images[k].depth_;
    depth.Prepare(camera.width, camera.height, 1, 4);
    float* out = depth.PointerAs<float>();
    // Open3D takes 0 for no depth.
    for (std::size_t i = 0; i < views[k].depth.size(); ++i)
      out[i] = std::isnan(views[k].depth[i]) ? 0.0f : views[k].depth[i];
    for (int i = 0; i < 16; ++i)
      extrinsics[k](i / 4, i % 4) = views[k].world_to_camera[std::size_t(i)];
    views[k].depth = {};
  }
  MeshRun run;
  run.input_rss_kb = currentRssKb();
  const auto start = std::chrono::steady_clock::now();
  open3d::pipelines::integration::ScalableTSDFVolume volume(
      voxel_mm, truncation_mm, open3d::pipelines::integration::TSDFVolumeColorType::NoColor);
  for (std::size_t k = 0; k < images.size(); ++k)
    volume.Integrate(images[k], intrinsic, extrinsics[k]);
  const std::shared_ptr<open3d::geometry::TriangleMesh> mesh = volume.ExtractTriangleMesh();
  run.ms = elapsedMs(start);
  run.peak_rss_kb = peakRssKb();
  run.notes = format("%zu voxel units of 16^3 voxels, %d OpenMP threads",
                     volume.volume_units_.size(), openmpThreads());
  takeMesh(*mesh, run);
  return run;
}

MeshRun open3dPoisson(std::vector<float> points, std::vector<float> normals, int depth,
                      double trim_quantile) {
  open3d::geometry::PointCloud cloud(toEigen(points));
  cloud.normals_ = toEigen(normals);
  points = {};
  normals = {};
  MeshRun run;
  run.input_rss_kb = currentRssKb();
  const auto start = std::chrono::steady_clock::now();
  auto [mesh, densities] =
      open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(cloud, std::size_t(depth));
  std::vector<double> sorted = densities;
  const auto nth = sorted.begin() + std::ptrdiff_t(trim_quantile * double(sorted.size()));
  std::nth_element(sorted.begin(), nth, sorted.end());
  std::vector<bool> low(densities.size());
  for (std::size_t i = 0; i < densities.size(); ++i) low[i] = densities[i] < *nth;
  const std::size_t untrimmed = mesh->triangles_.size();
  mesh->RemoveVerticesByMask(low);
  run.ms = elapsedMs(start);
  run.peak_rss_kb = peakRssKb();
  run.notes = format("%zu points, %zu triangles before the trim, %d OpenMP threads",
                     cloud.points_.size(), untrimmed, openmpThreads());
  takeMesh(*mesh, run);
  return run;
}

}  // namespace gridscan::bench
