// The peer libraries of bench suite `grid`, each behind a plain-array interface in its own
// translation unit, so PCL, Open3D and OpenCV headers never meet (nor meet gridscan's). Every
// function times only the peer's own call, as the median of `reps` runs, in milliseconds; data
// conversion into the peer's types happens before the clock starts.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "pipeline/core/camera_intrinsics.h"

namespace gridscan::bench {

// An organized cloud: width x height points, row-major, 3 floats each, NaN where no point.
struct OrganizedCloud {
  int width = 0, height = 0;
  std::vector<float> xyz;
};

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

// PCL OrganizedFastMesh, TRIANGLE_ADAPTIVE_CUT, with the given angle tolerance (radians) as its
// only cut (no distance tolerance, no maximum edge length).
double pclOrganizedFastMesh(const OrganizedCloud& cloud, float angle_tolerance, int reps,
                            Triangles& triangles);

// PCL IntegralImageNormalEstimation with AVERAGE_3D_GRADIENT (covariance = false) or
// COVARIANCE_MATRIX (true), PCL's default smoothing. Normals as 3 floats per pixel.
double pclIntegralImageNormals(const OrganizedCloud& cloud, bool covariance, int reps,
                               std::vector<float>& normals);

// PCL OrganizedNeighbor (projection-matrix estimation included), nearest neighbour of each query
// (3 floats each) on `threads` threads; the pixel index of each match, -1 when none.
double pclOrganizedNeighbor(const OrganizedCloud& target, const std::vector<float>& queries,
                            int threads, int reps, std::vector<std::int32_t>& pixel);

// The same search object's radiusSearch within `radius` (mm), keeping the nearest result: what
// overlap detection needs, searched only inside the projected bounding box of the sphere.
double pclOrganizedRadius(const OrganizedCloud& target, const std::vector<float>& queries,
                          float radius, int threads, int reps, std::vector<std::int32_t>& pixel);

// Open3D PointCloud::EstimateNormals with its default search (30 nearest neighbours), on the valid
// points (3 floats each), which is OpenMP-parallel; returns the thread count it may use in
// `threads`.
double open3dEstimateNormals(const std::vector<float>& points, int reps,
                             std::vector<float>& normals, int& threads);

// Open3D KDTreeFlann over `points`, built (single-threaded, as Open3D does) and then queried for
// the nearest neighbour of each query on `threads` threads; both inside the clock. The index into
// `points` of each match, and its distance.
double open3dKdTreeNearest(const std::vector<float>& points, const std::vector<float>& queries,
                           int threads, int reps, std::vector<std::int32_t>& index,
                           std::vector<float>& distance);

// OpenCV rgbd RgbdNormals, RGBD_NORMALS_METHOD_FALS, window 5, on the organized points with the
// camera's pinhole matrix (it has no distortion model). Also returns OpenCV's thread count.
double opencvFalsNormals(const OrganizedCloud& cloud, const CameraIntrinsics& camera, int reps,
                         std::vector<float>& normals, int& threads);

}  // namespace gridscan::bench
