// The reported standard deviations are honest: over 10 noise seeds each parameter's error against
// the simulator's truth lies within 3 of them, and their normalised errors scatter as a unit
// Gaussian would (neither far too small nor far too large). A 320 x 256 sensor behind the default
// lens keeps the 10 renders and solves quick; the board still spans about 200 pixels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "calib/rig_calibration.h"
#include "sim/scaled_sensor.h"
#include "simulated_session.h"

namespace gridscan::calib {
namespace {

struct Checked {
  const char* name;
  double error, sigma;
};

std::vector<Checked> errors(const CalibrationResult& r, const RigModel& truth) {
  const CameraIntrinsics& c = r.rig.camera->intrinsics();
  const CameraIntrinsics& ct = truth.camera->intrinsics();
  const CameraIntrinsics& p = r.rig.projector.intrinsics;
  const CameraIntrinsics& pt = truth.projector.intrinsics;
  const RigUncertainty& u = *r.rig.uncertainty;
  return {
      {"camera fx", c.fx - ct.fx, u.camera.fx},
      {"camera fy", c.fy - ct.fy, u.camera.fy},
      {"camera cx", c.cx - ct.cx, u.camera.cx},
      {"camera cy", c.cy - ct.cy, u.camera.cy},
      {"camera k1", c.distortion.k1 - ct.distortion.k1, u.camera.distortion.k1},
      {"projector fx", p.fx - pt.fx, u.projector.fx},
      {"projector fy", p.fy - pt.fy, u.projector.fy},
      {"projector cx", p.cx - pt.cx, u.projector.cx},
      {"projector cy", p.cy - pt.cy, u.projector.cy},
      {"projector k1", p.distortion.k1 - pt.distortion.k1, u.projector.distortion.k1},
      {"baseline",
       r.rig.camera_to_projector.translation.norm() - truth.camera_to_projector.translation.norm(),
       u.baseline_mm}};
}

TEST(UncertaintyHonesty, TenSeedsSmallSensor) {
  const sim::RigSpec rig = sim::withSensor(sim::RigSpec(), 320, 256);
  const RigModel truth = rig.model();
  const test::SimulatedSession session(rig, 12);
  double sum_squares = 0;
  int count = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const CalibrationResult result =
        calibrateRig(session.observe(seed), 320, 256, truth.projector.intrinsics.width,
                     truth.projector.intrinsics.height);
    std::string line;
    for (const Checked& c : errors(result, truth)) {
      const double z = c.error / c.sigma;
      EXPECT_LT(std::abs(z), 3) << "seed " << seed << ": " << c.name << " is off by " << c.error
                                << ", reported sigma " << c.sigma;
      sum_squares += z * z;
      ++count;
      char item[64];
      std::snprintf(item, sizeof item, " %+.2f", z);
      line += item;
    }
    std::printf("seed %2d: errors in sigmas%s\n", int(seed), line.c_str());
  }
  // For honest sigmas the RMS of the normalised errors is 1; over 110 of them, whatever their
  // correlations, well inside 0.5..1.5.
  const double rms = std::sqrt(sum_squares / count);
  std::printf("RMS of the normalised errors: %.3f\n", rms);
  EXPECT_GT(rms, 0.5);
  EXPECT_LT(rms, 1.5);
}

}  // namespace
}  // namespace gridscan::calib
