// The pinhole plus Brown-Conrady lens of CameraIntrinsics, templated so that Ceres differentiates
// it. Intrinsic parameter blocks are laid out as kIntrinsics numbers: fx fy cx cy k1 k2 p1 p2 k3.
#pragma once

#include <array>

#include "pipeline/core/camera_intrinsics.h"

namespace gridscan::calib {

inline constexpr int kIntrinsics = 9;
using IntrinsicBlock = std::array<double, kIntrinsics>;

IntrinsicBlock toBlock(const CameraIntrinsics& intrinsics);
// `like` gives the resolution.
CameraIntrinsics fromBlock(const IntrinsicBlock& block, const CameraIntrinsics& like);

// Normalized (x, y) -> distorted normalized.
template <typename T>
void distort(const T* k, const T& x, const T& y, T& xd, T& yd) {
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k[4] + r2 * (k[5] + r2 * k[8]));
  xd = x * radial + T(2) * k[6] * x * y + k[7] * (r2 + T(2) * x * x);
  yd = y * radial + k[6] * (r2 + T(2) * y * y) + T(2) * k[7] * x * y;
}

// Camera-frame point -> pixel.
template <typename T>
void projectPoint(const T* k, const T* point, T* pixel) {
  const T x = point[0] / point[2], y = point[1] / point[2];
  T xd, yd;
  distort(k, x, y, xd, yd);
  pixel[0] = k[0] * xd + k[2];
  pixel[1] = k[1] * yd + k[3];
}

// Pixel -> normalized (undistorted) coordinates by fixed-point iteration, which for lenses whose
// distortion is invertible over the image (CameraIntrinsics::validate) converges by orders of
// magnitude per step; a fixed count keeps it differentiable.
template <typename T, typename Pixel>
void normalizedFromPixel(const T* k, const Pixel& u, const Pixel& v, T& x, T& y) {
  const T xd = (T(u) - k[2]) / k[0], yd = (T(v) - k[3]) / k[1];
  x = xd;
  y = yd;
  for (int i = 0; i < 12; ++i) {
    const T r2 = x * x + y * y;
    const T radial = T(1) + r2 * (k[4] + r2 * (k[5] + r2 * k[8]));
    const T dx = T(2) * k[6] * x * y + k[7] * (r2 + T(2) * x * x);
    const T dy = k[6] * (r2 + T(2) * y * y) + T(2) * k[7] * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
}

}  // namespace gridscan::calib
