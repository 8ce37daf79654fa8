#include "pipeline/decode/internal/projector_triangulation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "pipeline/core/error.h"
#include "pipeline/decode/internal/simd.h"

namespace gridscan::detail {
namespace {

using Constants = ProjectorTriangulation::Constants;
constexpr int kMaxSteps = 6;
// A step count is enough when every sampled solution's point projects within this many projector
// pixels of the exact one's, far below the phase noise (hundredths of a pixel), or within
// kRoundingUlps units in the last place of its float depth where those move the point further:
// near the camera an ulp of depth is nearly 1e-4 px, and no step count beats the float solve's
// few roundings.
constexpr double kStepTolerancePx = 2e-4;
constexpr double kRoundingUlps = 4;

template <int kSteps, typename Count>
GRIDSCAN_DECODE_INLINE void column(const Constants& k, const float* rx, const float* ry,
                                   const float* up, int u0, Count n, float* __restrict depth) {
  for (int u = u0; u < u0 + n; ++u)
    depth[u] = columnPixel(k, rx[u], ry[u], up[u], std::integral_constant<int, kSteps>{});
}

template <int kSteps>
GRIDSCAN_DECODE_INLINE void columnChunks(const Constants& k, const float* rx, const float* ry,
                                         const float* up, int width, const std::uint8_t* live,
                                         float* __restrict depth) {
  forLiveChunksOrNaN(live, width, depth, [&](int u0, auto n) GRIDSCAN_DECODE_LAMBDA {
    column<kSteps>(k, rx, ry, up, u0, n, depth);
  });
}

GRIDSCAN_DECODE_LOOP void columnRowSteps(const Constants& k, int steps, const float* rx,
                                         const float* ry, const float* up, int width,
                                         const std::uint8_t* live, float* __restrict depth) {
  withCount<1, kMaxSteps>(steps, [&](auto n) GRIDSCAN_DECODE_LAMBDA {
    columnChunks<n>(k, rx, ry, up, width, live, depth);
  });
}

template <int kSteps, typename Count>
GRIDSCAN_DECODE_INLINE void pixel(const Constants& k, const float* rx, const float* ry,
                                  const float* up, const float* vp, int u0, Count n,
                                  float* __restrict depth) {
  for (int u = u0; u < u0 + n; ++u)
    depth[u] = projectorPixel(k, rx[u], ry[u], up[u], vp[u], std::integral_constant<int, kSteps>{});
}

template <int kSteps>
GRIDSCAN_DECODE_INLINE void pixelChunks(const Constants& k, const float* rx, const float* ry,
                                        const float* up, const float* vp, int width,
                                        const std::uint8_t* live, float* __restrict depth) {
  forLiveChunksOrNaN(live, width, depth, [&](int u0, auto n) GRIDSCAN_DECODE_LAMBDA {
    pixel<kSteps>(k, rx, ry, up, vp, u0, n, depth);
  });
}

GRIDSCAN_DECODE_LOOP void pixelRowSteps(const Constants& k, int steps, const float* rx,
                                        const float* ry, const float* up, const float* vp,
                                        int width, const std::uint8_t* live,
                                        float* __restrict depth) {
  withCount<1, kMaxSteps>(steps, [&](auto n) GRIDSCAN_DECODE_LAMBDA {
    pixelChunks<n>(k, rx, ry, up, vp, width, live, depth);
  });
}

// The projector-frame point of camera pixel (u, v) at depth z.
Eigen::Vector3d projectorPoint(const RigModel& rig, int u, int v, double z) {
  return rig.camera_to_projector * (rig.camera->ray(u, v).cast<double>() * z);
}

}  // namespace

ProjectorTriangulation::ProjectorTriangulation(const RigModel& rig) : rig_(rig) {
  rig.validate("rig");
  const Pose& pose = rig.camera_to_projector;
  for (int i = 0; i < 9; ++i) k_.r[i] = float(pose.rotation(i / 3, i % 3));
  for (int i = 0; i < 3; ++i) k_.t[i] = float(pose.translation[i]);
  const CameraIntrinsics& p = rig.projector.intrinsics;
  k_.fx = float(p.fx);
  k_.fy = float(p.fy);
  k_.cx = float(p.cx);
  k_.cy = float(p.cy);
  k_.k1 = float(p.distortion.k1);
  k_.k2 = float(p.distortion.k2);
  k_.k3 = float(p.distortion.k3);
  k_.p1 = float(p.distortion.p1);
  k_.p2 = float(p.distortion.p2);
  const Eigen::Vector3d& t = pose.translation;
  if (std::abs(t.x()) < 1e-3 * t.norm())
    throw Error(
        "rig: the camera-projector baseline has no component along the projector's x "
        "axis, so projector columns give no depth");

  // Sample camera pixels and projector columns over both images; keep the pairs whose solution is
  // in front of both devices and inside the projector's image.
  const int w = rig.camera->width(), h = rig.camera->height();
  std::vector<float> rx, ry, up, vp;
  std::vector<double> exact;
  for (int j = 0; j <= 16; ++j)
    for (int i = 0; i <= 16; ++i) {
      const int u = (w - 1) * i / 16, v = (h - 1) * j / 16;
      for (int c = 0; c <= 64; ++c) {
        const double column = (p.width - 1) * c / 64.0;
        const double z = columnDepth(u, v, column);
        if (!std::isfinite(z)) continue;
        const Eigen::Vector2d q = p.project(projectorPoint(rig, u, v, z));
        if (q.y() < -0.5 || q.y() > p.height - 0.5) continue;
        rx.push_back(rig.camera->rayX()(u, v));
        ry.push_back(rig.camera->rayY()(u, v));
        up.push_back(float(column));
        vp.push_back(float(q.y()));
        exact.push_back(z);
      }
    }
  // Each sample's allowance in projector pixels (see kRoundingUlps), and the largest ratio of a
  // solution's error, through the projection of its point, to it.
  std::vector<double> allowed(exact.size());
  for (std::size_t n = 0; n < exact.size(); ++n) {
    const Eigen::Vector3d ray(rx[n], ry[n], 1);
    const float z = float(exact[n]);
    const double ulp = double(std::nextafter(z, HUGE_VALF)) - double(z);
    const Eigen::Vector2d a = p.project(pose * (ray * exact[n]));
    const Eigen::Vector2d b = p.project(pose * (ray * (exact[n] + kRoundingUlps * ulp)));
    allowed[n] = std::max(kStepTolerancePx, (b - a).norm());
  }
  auto worst = [&](const std::vector<float>& depth) {
    double e = 0;
    for (std::size_t n = 0; n < depth.size(); ++n) {
      const Eigen::Vector3d ray(rx[n], ry[n], 1);
      const Eigen::Vector2d a = p.project(pose * (ray * double(depth[n])));
      const Eigen::Vector2d b = p.project(pose * (ray * exact[n]));
      e = std::max(e, std::isfinite(depth[n]) ? (a - b).norm() / allowed[n] : HUGE_VAL);
    }
    return e;
  };
  const int n = int(exact.size());
  std::vector<float> depth(exact.size());
  auto choose = [&](auto&& run, const char* what) {
    for (int steps = 1; steps <= kMaxSteps; ++steps) {
      run(steps);
      if (worst(depth) <= 1) return steps;
    }
    throw Error(std::string("rig: the projector's distortion is too strong for ") + what +
                ": Newton steps do not converge within " + std::to_string(kMaxSteps));
  };
  if (n == 0) throw Error("rig: no camera pixel sees the projector's image in front of both");
  column_steps_ = choose(
      [&](int steps) {
        columnRowSteps(k_, steps, rx.data(), ry.data(), up.data(), n, nullptr, depth.data());
      },
      "column triangulation");
  pixel_steps_ = choose(
      [&](int steps) {
        pixelRowSteps(k_, steps, rx.data(), ry.data(), up.data(), vp.data(), n, nullptr,
                      depth.data());
      },
      "pixel triangulation");
}

void ProjectorTriangulation::columnRow(int v, const float* projector_u, const std::uint8_t* live,
                                       float* depth) const {
  const int w = rig_.camera->width();
  columnRowSteps(k_, column_steps_, rig_.camera->rayX().row(v), rig_.camera->rayY().row(v),
                 projector_u, w, live, depth);
}

void ProjectorTriangulation::pixelRow(int v, const float* projector_u, const float* projector_v,
                                      const std::uint8_t* live, float* depth) const {
  const int w = rig_.camera->width();
  pixelRowSteps(k_, pixel_steps_, rig_.camera->rayX().row(v), rig_.camera->rayY().row(v),
                projector_u, projector_v, w, live, depth);
}

namespace {

// The double-precision reference: camera pixel (u, v)'s ray in the projector frame, its epipolar
// line y = m x + c, and the depth of the ray's point whose projector x_n is s.
struct ReferenceRay {
  ReferenceRay(const RigModel& rig, int u, int v)
      : w(rig.camera_to_projector.rotation * rig.camera->ray(u, v).cast<double>()),
        t(rig.camera_to_projector.translation) {
    const double vx = w.x() / w.z(), vy = w.y() / w.z();
    m = (t.y() - t.z() * vy) / (t.x() - t.z() * vx);
    c = vy - m * vx;
  }
  double depth(double s) const {
    const double z = (t.x() - t.z() * s) / (w.z() * s - w.x());
    return z > 0 && w.z() * z + t.z() > 0 ? z : std::numeric_limits<double>::quiet_NaN();
  }
  Eigen::Vector3d w, t;
  double m, c;
};

}  // namespace

double ProjectorTriangulation::columnDepth(int u, int v, double projector_u) const {
  const CameraIntrinsics& p = rig_.projector.intrinsics;
  const ReferenceRay ray(rig_, u, v);
  // Newton on the distorted column along the epipolar line, in double, to convergence.
  const double ud = (projector_u - p.cx) / p.fx;
  double s = ud;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d n(s, ray.m * s + ray.c);
    const Eigen::Matrix2d j = p.distortJacobian(n);
    const double step = (p.distort(n).x() - ud) / (j(0, 0) + ray.m * j(0, 1));
    s -= step;
    if (std::abs(step) < 1e-15) break;
  }
  return ray.depth(s);
}

double ProjectorTriangulation::pixelDepth(int u, int v, double projector_u,
                                          double projector_v) const {
  const CameraIntrinsics& p = rig_.projector.intrinsics;
  const ReferenceRay ray(rig_, u, v);
  const Eigen::Vector2d n = p.undistort({(projector_u - p.cx) / p.fx, (projector_v - p.cy) / p.fy});
  return ray.depth((n.x() + ray.m * (n.y() - ray.c)) / (1 + ray.m * ray.m));
}

}  // namespace gridscan::detail
