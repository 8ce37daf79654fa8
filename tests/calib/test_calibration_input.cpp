// The solver's bookkeeping on corners made from the truth with Gaussian noise (no images): too few
// views, an outlier view flagged by name, outlier corners, and corners whose phase neighbourhood
// is invalid or not a plane; the projection-uncertainty images hold the report's values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <span>
#include <string>

#include "calib/projector_corners.h"
#include "calib/report_images.h"
#include "calib/rig_calibration.h"
#include "pipeline/io/file_io.h"
#include "pipeline/io/png_image.h"
#include "sim/rig_spec.h"
#include "simulated_session.h"
#include "tests/support/error_text.h"
#include "tests/support/test_dir.h"

namespace gridscan::calib {
namespace {

RigModel truthRig() {
  return sim::RigSpec().model();
}

CalibrationResult solve(const std::vector<BoardObservation>& views) {
  const RigModel rig = truthRig();
  return calibrateRig(views, rig.camera->width(), rig.camera->height(),
                      rig.projector.intrinsics.width, rig.projector.intrinsics.height);
}

TEST(CalibrationInput, TooFewGoodViewsSaysHowManyMoreAndWhere) {
  std::vector<BoardObservation> views = test::syntheticViews(truthRig(), 5, 0.05, 0.005, 1);
  // Only the left half of the image has corners.
  for (BoardObservation& v : views)
    for (std::size_t i = v.corner.size(); i-- > 0;)
      if (v.camera[i].x() > 600) {
        v.corner.erase(v.corner.begin() + long(i)), v.object.erase(v.object.begin() + long(i));
        v.camera.erase(v.camera.begin() + long(i));
        v.projector.erase(v.projector.begin() + long(i));
      }
  views[4].found = false;
  views[4].problem = "no 10x8 checkerboard found in the white frame";
  views[3].corner.resize(5), views[3].object.resize(5), views[3].camera.resize(5),
      views[3].projector.resize(5);
  try {
    solve(views);
    FAIL() << "calibrated from 3 good views";
  } catch (const Error& e) {
    const std::string text = e.what();
    EXPECT_NE(text.find("3 good board views of 5"), std::string::npos) << text;
    EXPECT_NE(text.find("so 3 more"), std::string::npos) << text;
    EXPECT_NE(text.find("no corners yet in the top right, middle right, bottom right"),
              std::string::npos)
        << text;
  }
}

// Each map sample is an 8 x 8 block of thousandths of a pixel, so the image's maximum is the
// report's (the rig file's) maximum to the image's resolution.
TEST(CalibrationInput, ProjectionImagesHoldTheReportedUncertainty) {
  const CalibrationResult result = solve(test::syntheticViews(truthRig(), 12, 0.05, 0.005, 4));
  const auto dir = testing::freshTestDir();
  const RigUncertainty& u = *result.rig.uncertainty;
  for (const auto& [device, reported] :
       {std::pair{ProjectionDevice::kCamera, u.camera_projection_px},
        std::pair{ProjectionDevice::kProjector, u.projector_projection_px}}) {
    const auto path = dir / "projection.png";
    writeProjectionImage(path, result, device);
    const std::string bytes = readFile(path, 1 << 26, "a projection image");
    const Image16 image =
        decodePng16(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()),
                    path.string());
    EXPECT_EQ(image.width(), 8 * result.camera_projection_px.width());
    EXPECT_EQ(image.height(), 8 * result.camera_projection_px.height());
    std::uint16_t top = 0;
    for (int v = 0; v < image.height(); ++v)
      for (int u2 = 0; u2 < image.width(); ++u2) top = std::max(top, image(u2, v));
    std::printf("%s projection: image maximum %.3f px, reported %.4f px\n",
                device == ProjectionDevice::kCamera ? "camera" : "projector", top * 1e-3, reported);
    EXPECT_GT(reported, 0.001);
    EXPECT_NEAR(top * 1e-3, reported, 0.0005);
  }
}

TEST(CalibrationInput, OutlierViewIsFlaggedByName) {
  std::vector<BoardObservation> views = test::syntheticViews(truthRig(), 12, 0.05, 0.005, 2);
  // A view whose projector pixels are shifted 0.5 px, as if the projector moved during it.
  for (Eigen::Vector2d& p : views[5].projector) p.x() += 0.5;
  const CalibrationResult result = solve(views);
  for (const ViewResidual& v : result.views)
    EXPECT_EQ(v.outlier, v.name == "view_5") << v.name << ": projector RMS " << v.projector_rms_px;
}

TEST(CalibrationInput, OutlierCornersAreReportedAndDoNotPullTheSolution) {
  const RigModel truth = truthRig();
  std::vector<BoardObservation> views = test::syntheticViews(truth, 12, 0.05, 0.005, 3);
  views[2].camera[7] += Eigen::Vector2d(3, -2);
  views[8].projector[30] += Eigen::Vector2d(-1, 1);
  const CalibrationResult result = solve(views);
  int outliers = 0;
  for (const CornerResidual& c : result.corners) {
    const bool planted = (c.view == 2 && c.corner == 7) || (c.view == 8 && c.corner == 30);
    EXPECT_EQ(c.outlier, planted) << "view " << c.view << " corner " << c.corner;
    outliers += c.outlier;
  }
  EXPECT_EQ(outliers, 2);
  EXPECT_NEAR(result.rig.camera->intrinsics().fx, truth.camera->intrinsics().fx,
              4 * result.rig.uncertainty->camera.fx);
}

TEST(ProjectorCorners, RejectsInvalidPhaseAndNonPlanarNeighbourhoods) {
  // u_p = 2 u + 0.1 v, v_p = 0.2 u + 3 v: a plane everywhere but where broken below.
  Grid<float> pu(100, 60), pv(100, 60);
  for (int v = 0; v < 60; ++v)
    for (int u = 0; u < 100; ++u) pu(u, v) = 2.f * u + 0.1f * v, pv(u, v) = 0.2f * u + 3.f * v;
  for (int v = 0; v < 60; ++v)
    for (int u = 40; u < 50; ++u) pu(u, v) = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < 60; ++v)
    for (int u = 70; u < 100; ++u) pv(u, v) += 5;  // a step: an occlusion edge in the phase
  const std::vector<ProjectorCorner> corners =
      projectorCorners(pu, pv, {{20.3, 30.6}, {45, 30}, {70.2, 30}, {97, 30}});
  ASSERT_TRUE(corners[0].valid) << corners[0].rejected;
  EXPECT_NEAR(corners[0].projector.x(), 2 * 20.3 + 0.1 * 30.6, 1e-3);
  EXPECT_NEAR(corners[0].projector.y(), 0.2 * 20.3 + 3 * 30.6, 1e-3);
  EXPECT_FALSE(corners[1].valid);
  EXPECT_NE(corners[1].rejected.find("of its neighbourhood decoded"), std::string::npos)
      << corners[1].rejected;
  EXPECT_FALSE(corners[2].valid);
  EXPECT_NE(corners[2].rejected.find("fit a plane"), std::string::npos) << corners[2].rejected;
  EXPECT_FALSE(corners[3].valid);
  EXPECT_NE(corners[3].rejected.find("leaves the image"), std::string::npos) << corners[3].rejected;
}

}  // namespace
}  // namespace gridscan::calib
