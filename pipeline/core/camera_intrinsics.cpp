#include "pipeline/core/camera_intrinsics.h"

#include <Eigen/LU>

#include <cmath>
#include <string>

#include "pipeline/core/error.h"

namespace gridscan {

Eigen::Vector2d CameraIntrinsics::distort(const Eigen::Vector2d& n) const {
  const auto& d = distortion;
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
          y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y};
}

Eigen::Matrix2d CameraIntrinsics::distortJacobian(const Eigen::Vector2d& n) const {
  const auto& d = distortion;
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double dradial = d.k1 + r2 * (2 * d.k2 + 3 * d.k3 * r2);  // d(radial)/d(r2)
  Eigen::Matrix2d j;
  j(0, 0) = radial + 2 * x * x * dradial + 2 * d.p1 * y + 6 * d.p2 * x;
  j(0, 1) = 2 * x * y * dradial + 2 * d.p1 * x + 2 * d.p2 * y;
  j(1, 0) = 2 * x * y * dradial + 2 * d.p1 * x + 2 * d.p2 * y;
  j(1, 1) = radial + 2 * y * y * dradial + 6 * d.p1 * y + 2 * d.p2 * x;
  return j;
}

Eigen::Vector2d CameraIntrinsics::undistort(const Eigen::Vector2d& distorted) const {
  if (distortion.isZero()) return distorted;
  // Newton on distort(n) = distorted, from n = distorted. It converges quadratically for any lens
  // that validate() accepts; a few steps reach machine precision. Scalar code: this runs once per
  // pixel when a ray table is built.
  const auto& d = distortion;
  double x = distorted.x(), y = distorted.y();
  for (int i = 0; i < 20; ++i) {
    const double xx = x * x, yy = y * y, xy = x * y, r2 = xx + yy;
    const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    const double dradial = d.k1 + r2 * (2 * d.k2 + 3 * d.k3 * r2);
    const double ex = x * radial + 2 * d.p1 * xy + d.p2 * (r2 + 2 * xx) - distorted.x();
    const double ey = y * radial + d.p1 * (r2 + 2 * yy) + 2 * d.p2 * xy - distorted.y();
    const double j00 = radial + 2 * xx * dradial + 2 * d.p1 * y + 6 * d.p2 * x;
    const double j01 = 2 * xy * dradial + 2 * d.p1 * x + 2 * d.p2 * y;
    const double j11 = radial + 2 * yy * dradial + 6 * d.p1 * y + 2 * d.p2 * x;
    const double det = j00 * j11 - j01 * j01;  // the Jacobian is symmetric
    const double sx = (j11 * ex - j01 * ey) / det;
    const double sy = (j00 * ey - j01 * ex) / det;
    x -= sx;
    y -= sy;
    if (sx * sx + sy * sy < 1e-32) break;
  }
  return {x, y};
}

Eigen::Vector2d CameraIntrinsics::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d d = distort({p.x() / p.z(), p.y() / p.z()});
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector2d CameraIntrinsics::normalizedFromPixel(const Eigen::Vector2d& pixel) const {
  return undistort({(pixel.x() - cx) / fx, (pixel.y() - cy) / fy});
}

Eigen::Vector3d CameraIntrinsics::unproject(const Eigen::Vector2d& pixel, double depth) const {
  const Eigen::Vector2d n = normalizedFromPixel(pixel);
  return {n.x() * depth, n.y() * depth, depth};
}

Eigen::Vector2d CameraIntrinsics::undistortPixel(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = normalizedFromPixel(pixel);
  return {fx * n.x() + cx, fy * n.y() + cy};
}

void CameraIntrinsics::validate(std::string_view what) const {
  const std::string name(what);
  auto fail = [&](const std::string& why) { throw Error(name + ": " + why); };
  if (width <= 0 || height <= 0 || width > 32768 || height > 32768)
    fail("image size " + std::to_string(width) + "x" + std::to_string(height) +
         " is outside 1..32768");
  for (double v :
       {fx, fy, cx, cy, distortion.k1, distortion.k2, distortion.p1, distortion.p2, distortion.k3})
    if (!std::isfinite(v)) fail("a parameter is not a finite number");
  if (fx <= 0 || fy <= 0) fail("focal lengths fx and fy must be positive");
  // The distortion must be one-to-one over the image, or undistort() has no unique answer. Walk the
  // image border and a few inner rings: each point must round-trip and keep a positive Jacobian.
  for (int ring = 0; ring <= 4; ++ring) {
    const double s = 1.0 - ring * 0.2;
    const double u0 = cx + s * (-0.5 - cx), u1 = cx + s * (width - 0.5 - cx);
    const double v0 = cy + s * (-0.5 - cy), v1 = cy + s * (height - 0.5 - cy);
    for (int k = 0; k <= 64; ++k) {
      const double t = k / 64.0;
      for (const Eigen::Vector2d& pixel :
           {Eigen::Vector2d(u0 + t * (u1 - u0), v0), Eigen::Vector2d(u0 + t * (u1 - u0), v1),
            Eigen::Vector2d(u0, v0 + t * (v1 - v0)), Eigen::Vector2d(u1, v0 + t * (v1 - v0))}) {
        const Eigen::Vector2d n = normalizedFromPixel(pixel);
        const Eigen::Vector3d ray(n.x(), n.y(), 1.0);
        if (!n.allFinite() || (project(ray) - pixel).norm() > 1e-6 ||
            distortJacobian(n).determinant() <= 0)
          fail("lens distortion is not invertible over the image (at pixel " +
               std::to_string(pixel.x()) + ", " + std::to_string(pixel.y()) + ")");
      }
    }
  }
}

}  // namespace gridscan
