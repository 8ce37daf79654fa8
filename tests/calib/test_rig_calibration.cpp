// The calibration of the simulated default rig (lens distortion on camera and projector), 12 board
// poses at the default noise, against the simulator's truth and against OpenCV on the same
// corners. The session is rendered once, so its checks share one test.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <vector>

#include "calib/opencv_calibration.h"
#include "calib/rig_calibration.h"
#include "pipeline/decode/fringe_decoder.h"
#include "sim/frame_set_render.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "simulated_session.h"

namespace gridscan::calib {
namespace {

// RMS distance of a patch's points from their least-squares plane (mm).
double flatness(const DepthPatch& patch) {
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < patch.height(); ++v)
    for (int u = 0; u < patch.width(); ++u) {
      const float z = patch.depth()(u, v);
      if (!std::isnan(z)) points.push_back(patch.camera().unproject({u, v}, z));
    }
  Eigen::MatrixXd a(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    a.row(long(i)) << points[i].x(), points[i].y(), 1, b[long(i)] = points[i].z();
  const Eigen::Vector3d plane = a.colPivHouseholderQr().solve(b);
  // Residuals along z, turned into distances from the plane.
  return (a * plane - b).norm() / std::sqrt(double(points.size())) /
         std::sqrt(1 + plane.x() * plane.x() + plane.y() * plane.y());
}

TEST(RigCalibration, DefaultRigTwelvePoses) {
  const sim::RigSpec rig;
  const RigModel truth = rig.model();
  const test::SimulatedSession session(rig, 12);
  const std::vector<BoardObservation> views = session.observe(1);
  for (const BoardObservation& v : views) {
    ASSERT_TRUE(v.found) << v.name << ": " << v.problem;
    EXPECT_TRUE(v.rejected.empty()) << v.name << ": " << v.rejected.front();
  }
  const CameraIntrinsics& ct = truth.camera->intrinsics();
  const CameraIntrinsics& pt = truth.projector.intrinsics;
  const CalibrationResult result = calibrateRig(views, ct.width, ct.height, pt.width, pt.height);
  const CameraIntrinsics& c = result.rig.camera->intrinsics();
  const CameraIntrinsics& p = result.rig.projector.intrinsics;
  const RigUncertainty& u = *result.rig.uncertainty;
  const double baseline = result.rig.camera_to_projector.translation.norm();
  const double baseline_truth = truth.camera_to_projector.translation.norm();
  std::printf("camera    fx %+.4f fy %+.4f cx %+.4f cy %+.4f px (sd %.4f %.4f %.4f %.4f)\n",
              c.fx - ct.fx, c.fy - ct.fy, c.cx - ct.cx, c.cy - ct.cy, u.camera.fx, u.camera.fy,
              u.camera.cx, u.camera.cy);
  std::printf("projector fx %+.4f fy %+.4f cx %+.4f cy %+.4f px (sd %.4f %.4f %.4f %.4f)\n",
              p.fx - pt.fx, p.fy - pt.fy, p.cx - pt.cx, p.cy - pt.cy, u.projector.fx,
              u.projector.fy, u.projector.cx, u.projector.cy);
  std::printf("baseline %+.5f mm (sd %.5f); RMS camera %.4f projector %.4f px; depth sd %.4f mm\n",
              baseline - baseline_truth, u.baseline_mm, u.camera_rms_px, u.projector_rms_px,
              u.depth_mm);

  // The bounds.
  EXPECT_NEAR(c.fx, ct.fx, 1e-3 * ct.fx);
  EXPECT_NEAR(c.fy, ct.fy, 1e-3 * ct.fy);
  EXPECT_NEAR(p.fx, pt.fx, 1e-3 * pt.fx);
  EXPECT_NEAR(p.fy, pt.fy, 1e-3 * pt.fy);
  EXPECT_NEAR(c.cx, ct.cx, 0.5);
  EXPECT_NEAR(c.cy, ct.cy, 0.5);
  EXPECT_NEAR(p.cx, pt.cx, 0.5);
  EXPECT_NEAR(p.cy, pt.cy, 0.5);
  EXPECT_NEAR(baseline, baseline_truth, 1e-3 * baseline_truth);
  EXPECT_LT(u.camera_rms_px, 0.1);
  EXPECT_LT(u.projector_rms_px, 0.1);
  for (const ViewResidual& v : result.views) EXPECT_FALSE(v.outlier) << v.name;

  // OpenCV's stereoCalibrate on the same corners agrees within 3 of our standard deviations.
  const StereoCalibration cv =
      opencvStereoCalibrate(views, ct.width, ct.height, pt.width, pt.height);
  const CameraIntrinsics& cc = cv.rig.camera->intrinsics();
  const CameraIntrinsics& cp = cv.rig.projector.intrinsics;
  std::printf(
      "OpenCV stereoCalibrate - ours: camera fx %+.4f fy %+.4f cx %+.4f cy %+.4f, projector "
      "fx %+.4f fy %+.4f cx %+.4f cy %+.4f, baseline %+.5f (RMS %.4f px)\n",
      cc.fx - c.fx, cc.fy - c.fy, cc.cx - c.cx, cc.cy - c.cy, cp.fx - p.fx, cp.fy - p.fy,
      cp.cx - p.cx, cp.cy - p.cy, cv.rig.camera_to_projector.translation.norm() - baseline,
      cv.rms_px);
  EXPECT_NEAR(cc.fx, c.fx, 3 * u.camera.fx);
  EXPECT_NEAR(cc.fy, c.fy, 3 * u.camera.fy);
  EXPECT_NEAR(cc.cx, c.cx, 3 * u.camera.cx);
  EXPECT_NEAR(cc.cy, c.cy, 3 * u.camera.cy);
  EXPECT_NEAR(cp.fx, p.fx, 3 * u.projector.fx);
  EXPECT_NEAR(cp.fy, p.fy, 3 * u.projector.fy);
  EXPECT_NEAR(cp.cx, p.cx, 3 * u.projector.cx);
  EXPECT_NEAR(cp.cy, p.cy, 3 * u.projector.cy);
  EXPECT_NEAR(cv.rig.camera_to_projector.translation.norm(), baseline, 3 * u.baseline_mm);

  // Flatness: a tilted plane at three distances, decoded with the solved rig, against the same
  // frames decoded with the true rig (the decoding noise floor).
  const PatternSequence sequence;
  const FringeDecoder with_truth(truth, sequence), with_solution(result.rig, sequence);
  for (const char* distance : {"340", "400", "460"}) {
    const sim::Scene plane = sim::namedScene(std::string("plane:tilt=12,-8;distance=") + distance);
    const FrameSet frames = sim::renderFrameSet(sim::ViewRenderer(rig, plane, 0), sequence, 7);
    const double floor = flatness(with_truth.decode(frames));
    const double solved = flatness(with_solution.decode(frames));
    std::printf("plane at %s mm: flat to %.4f mm RMS, noise floor %.4f mm\n", distance, solved,
                floor);
    EXPECT_LT(solved, 3 * floor) << "plane at " << distance << " mm";
  }
}

}  // namespace
}  // namespace gridscan::calib
