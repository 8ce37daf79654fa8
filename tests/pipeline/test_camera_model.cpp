// CameraModel against OpenCV, the reference for the Brown-Conrady convention we follow.
#include <gtest/gtest.h>

#include <memory>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "pipeline/core/camera_model.h"
#include "pipeline/core/error.h"
#include "sim/default_rig.h"

namespace gridscan {
namespace {

cv::Mat cameraMatrix(const CameraIntrinsics& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

cv::Mat distCoeffs(const CameraIntrinsics& c) {
  const auto& d = c.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

// Lenses to test: the default one, a strong barrel, and a pincushion with large tangential terms.
std::vector<CameraIntrinsics> lenses() {
  CameraIntrinsics barrel = sim::defaultCameraIntrinsics();
  barrel.distortion = {-0.28, 0.09, 1e-3, -8e-4, -0.01};
  CameraIntrinsics pincushion = sim::defaultCameraIntrinsics();
  pincushion.fx = 1800;
  pincushion.fy = 1795;
  pincushion.distortion = {0.15, -0.05, -2e-3, 1.5e-3, 0.02};
  return {sim::defaultCameraIntrinsics(), barrel, pincushion};
}

TEST(CameraModel, ProjectMatchesOpenCvProjectPoints) {
  std::mt19937 rng(7);
  for (const CameraIntrinsics& lens : lenses()) {
    // Points inside the field of view, at scanner working distances.
    std::uniform_real_distribution<double> nx(-0.6 * lens.cx / lens.fx, 0.6 * lens.cx / lens.fx);
    std::uniform_real_distribution<double> ny(-0.6 * lens.cy / lens.fy, 0.6 * lens.cy / lens.fy);
    std::uniform_real_distribution<double> z(150, 1500);
    std::vector<cv::Point3d> points;
    for (int i = 0; i < 5000; ++i) {
      const double d = z(rng);
      points.emplace_back(nx(rng) * d, ny(rng) * d, d);
    }
    std::vector<cv::Point2d> reference;
    cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cameraMatrix(lens),
                      distCoeffs(lens), reference);
    double worst = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d ours = lens.project({points[i].x, points[i].y, points[i].z});
      worst = std::max(worst, (ours - Eigen::Vector2d(reference[i].x, reference[i].y)).norm());
    }
    EXPECT_LT(worst, 1e-6) << "worst disagreement with cv::projectPoints, px";
  }
}

TEST(CameraModel, UndistortIsTheExactInverseOfProjectOverTheWholeImage) {
  for (const CameraIntrinsics& lens : lenses()) {
    double worst = 0;
    for (int v = 0; v < lens.height; ++v)
      for (int u = 0; u < lens.width; ++u) {
        const Eigen::Vector2d pixel(u, v);
        const Eigen::Vector3d point = lens.unproject(pixel, 500.0);
        worst = std::max(worst, (lens.project(point) - pixel).norm());
      }
    EXPECT_LT(worst, 1e-6) << "worst round-trip error over every pixel, px";
  }
}

TEST(CameraModel, UndistortAgreesWithOpenCvUnderTightTermination) {
  for (const CameraIntrinsics& lens : lenses()) {
    std::vector<cv::Point2d> pixels;
    for (int v = 0; v < lens.height; v += 7)
      for (int u = 0; u < lens.width; u += 7) pixels.emplace_back(u, v);
    // OpenCV's default is 5 fixed-point iterations, far from converged at the corners; ask for
    // convergence instead.
    std::vector<cv::Point2d> reference;
    cv::undistortPoints(
        pixels, reference, cameraMatrix(lens), distCoeffs(lens), cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 1000, 1e-15));
    double worst = 0;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const Eigen::Vector2d ours = lens.normalizedFromPixel({pixels[i].x, pixels[i].y});
      const Eigen::Vector2d ref(reference[i].x, reference[i].y);
      worst = std::max(worst,
                       ((ours - ref).array() * Eigen::Array2d(lens.fx, lens.fy)).matrix().norm());
    }
    EXPECT_LT(worst, 1e-6) << "worst disagreement with cv::undistortPoints, px";
  }
}

TEST(CameraModel, RayTableHoldsTheUndistortedRayOfEachPixel) {
  const auto model = CameraModel::shared(sim::defaultCameraIntrinsics());
  double worst = 0;
  for (int v = 0; v < model->height(); v += 3)
    for (int u = 0; u < model->width(); u += 3) {
      const Eigen::Vector3d ray = model->ray(u, v).cast<double>();
      worst = std::max(worst, (model->project(ray * 400.0) - Eigen::Vector2d(u, v)).norm());
    }
  // float32 rays: relative rounding 2^-24 of |x| <= 0.3, times fx ~ 3333 px.
  EXPECT_LT(worst, 0.3 * 3334 * 6e-8 * 4);
  EXPECT_EQ(model->rayTableBytes(), std::size_t(1280 * 1024 * 8));
}

TEST(CameraModel, SharedInternsEqualIntrinsics) {
  const auto a = CameraModel::shared(sim::defaultCameraIntrinsics());
  const auto b = CameraModel::shared(sim::defaultCameraIntrinsics());
  EXPECT_EQ(a.get(), b.get());
  CameraIntrinsics other = sim::defaultCameraIntrinsics();
  other.fx += 1;
  EXPECT_NE(CameraModel::shared(other).get(), a.get());
}

// A client reading one patch at a time drops each patch before it decodes the next; the last model
// is kept for it, and let go once another camera's is asked for.
TEST(CameraModel, SharedHoldsTheLastModelOnly) {
  CameraIntrinsics small{
      .width = 64, .height = 48, .fx = 80, .fy = 80, .cx = 31.5, .cy = 23.5, .distortion = {}};
  std::weak_ptr<const CameraModel> first = CameraModel::shared(small);
  EXPECT_FALSE(first.expired()) << "the last model was not held";
  EXPECT_EQ(CameraModel::shared(small), first.lock()) << "the same camera built a second model";
  CameraIntrinsics other = small;
  other.fx += 1;
  const std::weak_ptr<const CameraModel> second = CameraModel::shared(other);
  EXPECT_TRUE(first.expired()) << "a model no longer the last is still held";
  EXPECT_FALSE(second.expired());
}

TEST(CameraModel, RejectsBadIntrinsicsWithAClearMessage) {
  CameraIntrinsics bad = sim::defaultCameraIntrinsics();
  bad.fx = -1;
  EXPECT_THROW(CameraModel{bad}, Error);
  bad = sim::defaultCameraIntrinsics();
  bad.width = 0;
  EXPECT_THROW(CameraModel{bad}, Error);
  bad = sim::defaultCameraIntrinsics();
  bad.distortion.k1 = -3.0;  // folds back on itself inside the image
  try {
    CameraModel model(bad);
    FAIL() << "a non-invertible lens was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not invertible"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gridscan
