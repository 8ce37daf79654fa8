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
#include "rig_errors.h"
#include "sim/scaled_sensor.h"
#include "simulated_session.h"

namespace gridscan::calib {
namespace {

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
    for (const test::ParameterError& c : test::parameterErrors(result.rig, truth)) {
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
