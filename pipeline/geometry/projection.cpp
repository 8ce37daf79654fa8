#include "pipeline/geometry/projection.h"

#include <algorithm>

#include "pipeline/internal/branchless.h"

namespace gridscan {

double projectionRadiusSquaredLimit(const CameraModel& camera) {
  const Grid<float>& rx = camera.rayX();
  const Grid<float>& ry = camera.rayY();
  double most = 0;
  auto take = [&](int u, int v) {
    most = std::max(most, double(rx(u, v)) * rx(u, v) + double(ry(u, v)) * ry(u, v));
  };
  for (int u = 0; u < camera.width(); ++u) take(u, 0), take(u, camera.height() - 1);
  for (int v = 0; v < camera.height(); ++v) take(0, v), take(camera.width() - 1, v);
  return 1.25 * most;
}

ProjectionLens::ProjectionLens(const CameraModel& camera) {
  const CameraIntrinsics& in = camera.intrinsics();
  fx = float(in.fx), fy = float(in.fy), cx = float(in.cx), cy = float(in.cy);
  k1 = float(in.distortion.k1), k2 = float(in.distortion.k2), k3 = float(in.distortion.k3);
  p1 = float(in.distortion.p1), p2 = float(in.distortion.p2);
  r2_limit = float(projectionRadiusSquaredLimit(camera));
}

GRIDSCAN_ROW_LOOP
void projectRow(const float* depth, const float* ray_x, const float* ray_y, int n,
                const Eigen::Matrix3f& rot, const Eigen::Vector3f& tr, const ProjectionLens& lens,
                int tw, int th, float* __restrict out_x, float* __restrict out_y,
                float* __restrict out_z, std::int32_t* __restrict out_cu,
                std::int32_t* __restrict out_cv) {
  const float r00 = rot(0, 0), r01 = rot(0, 1), r02 = rot(0, 2);
  const float r10 = rot(1, 0), r11 = rot(1, 1), r12 = rot(1, 2);
  const float r20 = rot(2, 0), r21 = rot(2, 1), r22 = rot(2, 2);
  const float t0 = tr.x(), t1 = tr.y(), t2 = tr.z();
  // Pixel centres are rounded as floor(p + 0.5) by truncating p + 0.5 + kShift, with p clamped
  // to [-kMargin, size + kMargin] first: that keeps the conversion defined and positive.
  constexpr float kMargin = 64, kShift = 128;
  const float u_max = float(tw) + kMargin, v_max = float(th) + kMargin;
  for (int u = 0; u < n; ++u) {
    const float d = depth[u], rx = ray_x[u], ry = ray_y[u];
    const float x = d * (r00 * rx + r01 * ry + r02) + t0;
    const float y = d * (r10 * rx + r11 * ry + r12) + t1;
    const float z = d * (r20 * rx + r21 * ry + r22) + t2;
    const float inv_z = 1.0f / z;
    const float xn = x * inv_z, yn = y * inv_z;
    const float xx = xn * xn, yy = yn * yn, xy = xn * yn, r2 = xx + yy;
    const float radial = 1.0f + r2 * (lens.k1 + r2 * (lens.k2 + r2 * lens.k3));
    const float xd = xn * radial + 2.0f * lens.p1 * xy + lens.p2 * (r2 + 2.0f * xx);
    const float yd = yn * radial + lens.p1 * (r2 + 2.0f * yy) + 2.0f * lens.p2 * xy;
    const float pu = std::min(u_max, std::max(-kMargin, lens.fx * xd + lens.cx));
    const float pv = std::min(v_max, std::max(-kMargin, lens.fy * yd + lens.cy));
    // NaN depth makes z NaN, and z > 0 false.
    const bool ok = (z > 0) & (r2 <= lens.r2_limit);
    out_x[u] = x;
    out_y[u] = y;
    out_z[u] = z;
    const std::int32_t cu = std::int32_t(pu + (0.5f + kShift)) - std::int32_t(kShift);
    const std::int32_t cv = std::int32_t(pv + (0.5f + kShift)) - std::int32_t(kShift);
    out_cu[u] = detail::select(ok, cu, kProjectsNowhere);
    out_cv[u] = detail::select(ok, cv, kProjectsNowhere);
  }
}

}  // namespace gridscan
