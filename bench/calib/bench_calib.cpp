// Suite `calib`: the rig calibration's solve (calib::calibrateRig: OpenCV's start, three rounds of
// the Ceres bundle adjustment and the covariance) for 12 and 40 board poses, against OpenCV's
// stereoCalibrate (with its own calibrateCamera start per device) on the same correspondences in
// the same run. The corners come from the simulator's truth with the noise the rendered sessions
// show (camera 0.05 px, projector 0.004 px), so the suite renders nothing.
#include <cstdio>
#include <string>

#include "bench/report.h"
#include "bench/timing.h"
#include "calib/opencv_calibration.h"
#include "calib/rig_calibration.h"
#include "sim/rig_spec.h"
#include "tests/calib/simulated_session.h"

using namespace gridscan;

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "build/bench/calib.json";
  const RigModel truth = sim::RigSpec().model();
  const int cw = truth.camera->width(), ch = truth.camera->height();
  const int pw = truth.projector.intrinsics.width, ph = truth.projector.intrinsics.height;
  bench::Report report("calib");
  for (const int poses : {12, 40}) {
    const std::vector<calib::BoardObservation> views =
        calib::test::syntheticViews(truth, poses, 0.05, 0.004, 1);
    const double ours = bench::medianMs(3, [&] { calib::calibrateRig(views, cw, ch, pw, ph); });
    const double opencv =
        bench::medianMs(3, [&] { calib::opencvStereoCalibrate(views, cw, ch, pw, ph); });
    report.add({"solve " + std::to_string(poses) + " poses", ours, "ms", "OpenCV stereoCalibrate",
                opencv,
                std::to_string(poses * (int(views[0].corner.size()))) +
                    " corners; ours includes its calibrateCamera start, three bundle "
                    "adjustment rounds and the covariance with the uncertainty maps"});
  }
  report.write(out);
  return 0;
}
