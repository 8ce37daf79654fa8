// PCL peers of bench suite `grid`.
#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/organized.h>
#include <pcl/surface/organized_fast_mesh.h>

#include <algorithm>
#include <thread>

#include "bench/grid/peers.h"
#include "bench/timing.h"

namespace gridscan::bench {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const OrganizedCloud& cloud) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(std::uint32_t(cloud.width),
                                                              std::uint32_t(cloud.height));
  out->is_dense = false;
  for (std::size_t i = 0; i < out->size(); ++i)
    (*out)[i] = pcl::PointXYZ(cloud.xyz[3 * i], cloud.xyz[3 * i + 1], cloud.xyz[3 * i + 2]);
  return out;
}

// Splits [0, n) into `threads` ranges run in parallel.
template <typename Body>
void parallelRanges(std::size_t n, int threads, const Body& body) {
  std::vector<std::jthread> workers;
  for (int i = 1; i < threads; ++i)
    workers.emplace_back(body, n * std::size_t(i) / std::size_t(threads),
                         n * std::size_t(i + 1) / std::size_t(threads));
  body(0, n / std::size_t(threads));
}

}  // namespace

double pclOrganizedFastMesh(const OrganizedCloud& cloud, float angle_tolerance, int reps,
                            Triangles& triangles) {
  const auto input = toPcl(cloud);
  pcl::OrganizedFastMesh<pcl::PointXYZ> mesher;
  mesher.setInputCloud(input);
  mesher.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZ>::TRIANGLE_ADAPTIVE_CUT);
  mesher.setTrianglePixelSize(1);
  mesher.setAngleTolerance(angle_tolerance);
  mesher.setDistanceTolerance(-1.0f);
  mesher.unsetMaxEdgeLength();
  mesher.setViewpoint(Eigen::Vector3f::Zero());
  std::vector<pcl::Vertices> polygons;
  const double ms = medianMs(reps, [&] { mesher.reconstruct(polygons); });
  triangles.clear();
  for (const pcl::Vertices& p : polygons)
    triangles.push_back(
        {std::uint32_t(p.vertices[0]), std::uint32_t(p.vertices[1]), std::uint32_t(p.vertices[2])});
  return ms;
}

double pclIntegralImageNormals(const OrganizedCloud& cloud, bool covariance, int reps,
                               std::vector<float>& normals) {
  using Estimator = pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal>;
  const auto input = toPcl(cloud);
  Estimator estimator;
  estimator.setNormalEstimationMethod(covariance ? Estimator::COVARIANCE_MATRIX
                                                 : Estimator::AVERAGE_3D_GRADIENT);
  estimator.setInputCloud(input);
  pcl::PointCloud<pcl::Normal> out;
  const double ms = medianMs(reps, [&] { estimator.compute(out); });
  normals.resize(3 * out.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    for (int k = 0; k < 3; ++k) normals[3 * i + std::size_t(k)] = out[i].normal[k];
  return ms;
}

double pclOrganizedNeighbor(const OrganizedCloud& target, const std::vector<float>& queries,
                            int threads, int reps, std::vector<std::int32_t>& pixel) {
  const auto input = toPcl(target);
  const std::size_t n = queries.size() / 3;
  pixel.assign(n, -1);
  // Its default eps (1e-4 mean squared pixel error) rejects any lens with distortion as "not from
  // a projective device"; a loose eps lets it run with its pinhole fit, and its search (which
  // widens the window until the answer is certain) stays exact.
  const double ms = medianMs(reps, [&] {
    pcl::search::OrganizedNeighbor<pcl::PointXYZ> search(false, 1e6f);
    search.setInputCloud(input);
    parallelRanges(n, threads, [&](std::size_t begin, std::size_t end) {
      pcl::Indices index(1);
      std::vector<float> distance(1);
      for (std::size_t i = begin; i < end; ++i) {
        const pcl::PointXYZ q(queries[3 * i], queries[3 * i + 1], queries[3 * i + 2]);
        pixel[i] = search.nearestKSearch(q, 1, index, distance) > 0 ? index[0] : -1;
      }
    });
  });
  return ms;
}

double pclOrganizedRadius(const OrganizedCloud& target, const std::vector<float>& queries,
                          float radius, int threads, int reps, std::vector<std::int32_t>& pixel) {
  const auto input = toPcl(target);
  const std::size_t n = queries.size() / 3;
  pixel.assign(n, -1);
  return medianMs(reps, [&] {
    pcl::search::OrganizedNeighbor<pcl::PointXYZ> search(false, 1e6f);
    search.setInputCloud(input);
    parallelRanges(n, threads, [&](std::size_t begin, std::size_t end) {
      pcl::Indices index;
      std::vector<float> distance;
      for (std::size_t i = begin; i < end; ++i) {
        const pcl::PointXYZ q(queries[3 * i], queries[3 * i + 1], queries[3 * i + 2]);
        search.radiusSearch(q, radius, index, distance);
        const auto nearest = std::min_element(distance.begin(), distance.end());
        pixel[i] = nearest == distance.end() ? -1 : index[std::size_t(nearest - distance.begin())];
      }
    });
  });
}

}  // namespace gridscan::bench
