// Triangulation of decoded projector coordinates through a RigModel (internal to pipeline/decode).
//
// A camera pixel's ray r = (x, y, 1) (the CameraModel's shared ray table, camera distortion
// already undone) is, in the projector frame, P(z) = z w + t with w = R r, z the camera depth. Its
// image in the projector's normalised plane is the epipolar line through the vanishing point
// w / w_z with direction (t_x - t_z v_x, t_y - t_z v_y), so y_n = m x_n + c on it. A decoded column
// u_p is a distorted coordinate: the depth solves
//   fx * D_x(s, m s + c) + cx = u_p,   z = (t_x - t_z s) / (w_z s - w_x)
// for s = x_n, D the projector's Brown-Conrady distortion. s starts from the radial inverse of the
// pixel and takes a fixed number of Newton steps, chosen in the constructor as the fewest that
// reach 2e-4 projector pixels everywhere in the projector's image; everything per pixel comes from
// the ray table and a few rig constants, so no per-pixel table is read besides the rays.
// With both coordinates, (u_p, v_p) is undistorted by 2D Newton steps and the depth is that of the
// point of the epipolar line nearest to it in the projector's normalised plane: the ray-ray
// intersection, measured where the projector's coordinates are (a 3D midpoint of two rays at a
// few degrees would lose float precision).
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "pipeline/core/rig_model.h"

namespace gridscan::detail {

class ProjectorTriangulation {
 public:
  // Throws gridscan::Error when the rig is invalid, or when its baseline gives vertical fringes no
  // parallax (the epipolar lines would run along the projector's columns).
  explicit ProjectorTriangulation(const RigModel& rig);

  // Camera row v: depth from the projector column of each pixel (NaN in -> NaN out; NaN where the
  // point is not in front of both camera and projector, and in the chunks `live` marks dead, see
  // simd.h; nullptr: none is).
  void columnRow(int v, const float* projector_u, const std::uint8_t* live, float* depth) const;
  // Camera row v: depth from both projector coordinates.
  void pixelRow(int v, const float* projector_u, const float* projector_v, const std::uint8_t* live,
                float* depth) const;

  // The double-precision solution for one pixel, by Newton to convergence; for tests and for
  // choosing the step counts. NaN when there is none in front of camera and projector.
  double columnDepth(int u, int v, double projector_u) const;
  double pixelDepth(int u, int v, double projector_u, double projector_v) const;

  int columnSteps() const { return column_steps_; }
  int pixelSteps() const { return pixel_steps_; }

  struct Constants {
    float r[9], t[3];
    float fx, fy, cx, cy, k1, k2, k3, p1, p2;
  };

 private:
  RigModel rig_;
  Constants k_;
  int column_steps_ = 1;
  int pixel_steps_ = 1;
};

}  // namespace gridscan::detail
