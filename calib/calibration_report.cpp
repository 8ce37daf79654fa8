#include "calib/calibration_report.h"

#include <cstdarg>
#include <cstdio>

namespace gridscan::calib {
namespace {

class Text {
 public:
  [[gnu::format(printf, 2, 3)]] void line(const char* format, ...) {
    char buffer[512];
    va_list args;
    va_start(args, format);
    std::vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    text_ += buffer;
    text_ += '\n';
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

void intrinsics(Text& t, const char* name, const CameraIntrinsics& c, const IntrinsicsSigma& s) {
  const Distortion& d = c.distortion;
  const Distortion& e = s.distortion;
  t.line("%s %dx%d", name, c.width, c.height);
  t.line("  fx %.4f +- %.4f   fy %.4f +- %.4f", c.fx, s.fx, c.fy, s.fy);
  t.line("  cx %.4f +- %.4f   cy %.4f +- %.4f", c.cx, s.cx, c.cy, s.cy);
  t.line("  k1 %.6f +- %.6f  k2 %.6f +- %.6f  k3 %.6f +- %.6f", d.k1, e.k1, d.k2, e.k2, d.k3, e.k3);
  t.line("  p1 %.3e +- %.1e  p2 %.3e +- %.1e", d.p1, e.p1, d.p2, e.p2);
}

}  // namespace

std::string calibrationReport(const CalibrationResult& r,
                              const std::vector<BoardObservation>& views) {
  Text t;
  const RigUncertainty& u = *r.rig.uncertainty;
  t.line(
      "gridscan calibration: %d views, %d corners, %d iterations, last round's cost %.6g -> %.6g",
      u.views, u.corners, r.iterations, r.initial_cost, r.final_cost);
  t.line("noise estimated from the residuals: camera %.4f px, projector %.4f px per coordinate",
         r.camera_sigma_px, r.projector_sigma_px);
  t.line("reprojection RMS (inliers): camera %.4f px, projector %.4f px", u.camera_rms_px,
         u.projector_rms_px);
  t.line("%s", "");
  intrinsics(t, "camera", r.rig.camera->intrinsics(), u.camera);
  intrinsics(t, "projector", r.rig.projector.intrinsics, u.projector);
  const Eigen::Vector3d& x = r.rig.camera_to_projector.translation;
  t.line("camera_to_projector translation %.4f %.4f %.4f mm (+- %.4f %.4f %.4f)", x.x(), x.y(),
         x.z(), u.translation_mm.x(), u.translation_mm.y(), u.translation_mm.z());
  t.line("  rotation +- %.2e %.2e %.2e rad; baseline %.4f +- %.4f mm", u.rotation_rad.x(),
         u.rotation_rad.y(), u.rotation_rad.z(), x.norm(), u.baseline_mm);
  t.line(
      "at the working distance %.1f mm (max over the image, 1 sigma): camera projection %.4f "
      "px, projector projection %.4f px, depth %.4f mm",
      u.working_distance_mm, u.camera_projection_px, u.projector_projection_px, u.depth_mm);
  t.line("%s", "");
  t.line("views (RMS per coordinate):");
  int flagged = 0;
  for (const ViewResidual& v : r.views) {
    t.line("  %-16s %3d corners  camera %.4f px  projector %.4f px  %d outlier corners%s",
           v.name.c_str(), v.corners, v.camera_rms_px, v.projector_rms_px, v.outlier_corners,
           v.outlier ? "  OUTLIER VIEW" : "");
    flagged += v.outlier;
  }
  if (flagged) t.line("%d outlier views: check them, or capture them again", flagged);
  for (const std::string& s : r.skipped) t.line("  skipped %s", s.c_str());
  int outliers = 0;
  for (const CornerResidual& c : r.corners)
    if (c.outlier) {
      if (outliers++ == 0) t.line("outlier corners (residual observed - predicted):");
      t.line("  %s corner %d: camera %+.3f %+.3f px, projector %+.3f %+.3f px",
             r.views[std::size_t(c.view)].name.c_str(), c.corner, c.camera_px.x(), c.camera_px.y(),
             c.projector_px.x(), c.projector_px.y());
    }
  for (const BoardObservation& v : views)
    for (const std::string& why : v.rejected)
      t.line("  %s: rejected %s", v.name.c_str(), why.c_str());
  return t.text();
}

}  // namespace gridscan::calib
