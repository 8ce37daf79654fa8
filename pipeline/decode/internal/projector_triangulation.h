// Triangulation of decoded projector coordinates through a RigModel (internal to pipeline/decode):
// the camera depth (mm) of each pixel of a camera row from its projector column u_p, or from both
// coordinates (u_p, v_p), under both lenses' distortion, to within 2e-4 projector pixels of the
// exact solution (or 4 ulps of the float depth where those are more). docs/decoding.md has the
// maths.
#pragma once

#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "pipeline/core/rig_model.h"
#include "pipeline/decode/internal/simd.h"

namespace gridscan::detail {

class ProjectorTriangulation {
 public:
  // Chooses the Newton step counts. Throws gridscan::Error when the rig is invalid, when its
  // baseline gives vertical fringes no parallax (the epipolar lines would run along the
  // projector's columns), when no camera pixel sees the projector's image in front of both, or when
  // the projector's distortion needs more Newton steps than the row functions take.
  explicit ProjectorTriangulation(const RigModel& rig);

  // Camera row v: depth from the projector column of each pixel (NaN in -> NaN out; NaN where the
  // point is not in front of both camera and projector, and in the chunks `live` marks dead, see
  // simd.h; nullptr: none is), by columnSteps() Newton steps.
  void columnRow(int v, const float* projector_u, const std::uint8_t* live, float* depth) const;
  // Camera row v: depth from both projector coordinates, by pixelSteps() Newton steps.
  void pixelRow(int v, const float* projector_u, const float* projector_v, const std::uint8_t* live,
                float* depth) const;

  // The double-precision solution for one pixel, by Newton to convergence; for tests and for
  // choosing the step counts. NaN when there is none in front of camera and projector.
  double columnDepth(int u, int v, double projector_u) const;
  double pixelDepth(int u, int v, double projector_u, double projector_v) const;

  // The fewest steps that reach the tolerance at every sampled pixel and column.
  int columnSteps() const { return column_steps_; }
  int pixelSteps() const { return pixel_steps_; }

  // What the per-pixel steps below read besides the ray table: the rig as float.
  struct Constants {
    float r[9], t[3];  // camera to projector: rotation (row-major) and translation (mm)
    float fx, fy, cx, cy, k1, k2, k3, p1, p2;  // the projector's intrinsics and distortion
  };
  const Constants& constants() const { return k_; }

 private:
  RigModel rig_;
  Constants k_;
  int column_steps_ = 1;
  int pixel_steps_ = 1;
};

// The per-pixel steps of the row functions (triangulation_pixel.inc).

#if !defined(GRIDSCAN_DECODE_PIXEL_PER_TARGET)  // see decode_kernel.cpp
#include "pipeline/decode/internal/triangulation_pixel.inc"
#endif

}  // namespace gridscan::detail
