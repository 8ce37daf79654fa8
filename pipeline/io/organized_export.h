// The organized point cloud export: a patch as a PCD v0.7 binary file that keeps the pixel grid,
// so PCL (pcl::io::loadPCDFile) reads it as an organized cloud and Open3D (read_point_cloud with
// remove_nan_points=False) keeps the row-major order. Points are in the camera frame, millimetres,
// float32, NaN x y z where the pixel has no point; VIEWPOINT is the patch pose (camera to world).
#pragma once

#include <array>
#include <filesystem>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/grid.h"
#include "pipeline/core/pose.h"

namespace gridscan {

// Writes atomically (a temporary beside `path`, renamed over it). Throws gridscan::Error when the
// file cannot be written.
void writeOrganizedPcd(const std::filesystem::path& path, const DepthPatch& patch);

struct OrganizedPcd {
  Grid<std::array<float, 3>> points;  // x y z per pixel, NaN where no point
  Pose viewpoint;                     // the VIEWPOINT line: camera to world
};

// Reads a file of exactly the form writeOrganizedPcd makes. Throws gridscan::Error naming the file
// and the problem for anything else (other fields or types, ascii or compressed data, POINTS not
// WIDTH * HEIGHT, a size that does not match).
OrganizedPcd readOrganizedPcd(const std::filesystem::path& path);

}  // namespace gridscan
