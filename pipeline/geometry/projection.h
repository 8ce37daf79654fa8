// Projecting camera-frame points to the pixels of a camera through its full lens model (distortion
// included), in float, a row at a time: the step that makes a search projective (paper 4.3),
// shared by the nearest-point search (nearest_point.h) and ICP (pipeline/registration/icp.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "pipeline/core/camera_model.h"

namespace gridscan {

// Squared normalised radius beyond which nothing is projected: 1.25 times the largest over the
// image border. It covers a search window's reach past the border, and stays inside the radius
// where a distortion polynomial can turn back and map far-off-axis points into the image.
double projectionRadiusSquaredLimit(const CameraModel& camera);

// A camera's model in float for the hot loops.
struct ProjectionLens {
  float fx, fy, cx, cy, k1, k2, k3, p1, p2, r2_limit;
  explicit ProjectionLens(const CameraModel& camera);
};

// The pixel of a point that projects nowhere (behind the camera, beyond the radius limit, or from
// a NaN depth): far outside any image, so every bounds test rejects it.
inline constexpr std::int32_t kProjectsNowhere = -(1 << 20);

// Moves the n points ray * depth of one source row (rays and depths of one row of the source
// grid) by (rot, tr) into the camera of `lens`, whose image is tw x th, and projects them: the
// moved points into out_x, out_y, out_z, and the nearest pixel centre into out_cu, out_cv
// (kProjectsNowhere where there is none; otherwise within 64 pixels of the image). The loop
// vectorises (restrict-qualified outputs, branchless selects).
void projectRow(const float* depth, const float* ray_x, const float* ray_y, int n,
                const Eigen::Matrix3f& rot, const Eigen::Vector3f& tr, const ProjectionLens& lens,
                int tw, int th, float* __restrict out_x, float* __restrict out_y,
                float* __restrict out_z, std::int32_t* __restrict out_cu,
                std::int32_t* __restrict out_cv);

}  // namespace gridscan
