#include "calib/opencv_calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "pipeline/core/camera_model.h"

namespace gridscan::calib {
namespace {

using Points3 = std::vector<std::vector<cv::Point3f>>;
using Points2 = std::vector<std::vector<cv::Point2f>>;

Points3 objectPoints(const std::vector<BoardObservation>& views) {
  Points3 out;
  for (const BoardObservation& v : views) {
    out.emplace_back();
    for (const Eigen::Vector3d& p : v.object)
      out.back().emplace_back(float(p.x()), float(p.y()), float(p.z()));
  }
  return out;
}

Points2 imagePoints(const std::vector<BoardObservation>& views, Device device) {
  Points2 out;
  for (const BoardObservation& v : views) {
    out.emplace_back();
    for (const Eigen::Vector2d& p : device == Device::kCamera ? v.camera : v.projector)
      out.back().emplace_back(float(p.x()), float(p.y()));
  }
  return out;
}

CameraIntrinsics intrinsicsOf(const cv::Mat& k, const cv::Mat& d, int width, int height) {
  CameraIntrinsics c;
  c.width = width, c.height = height;
  c.fx = k.at<double>(0, 0), c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2), c.cy = k.at<double>(1, 2);
  c.distortion = {d.at<double>(0), d.at<double>(1), d.at<double>(2), d.at<double>(3),
                  d.at<double>(4)};
  return c;
}

cv::Mat matrixOf(const CameraIntrinsics& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

cv::Mat distortionOf(const CameraIntrinsics& c) {
  const Distortion& d = c.distortion;
  return (cv::Mat_<double>(1, 5) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

Pose poseOf(const cv::Mat& rvec, const cv::Mat& tvec) {
  return Pose::fromAxisAngle({rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)},
                             {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)});
}

}  // namespace

DeviceCalibration opencvCalibrateDevice(const std::vector<BoardObservation>& views, Device device,
                                        int width, int height) {
  cv::Mat k, d;
  std::vector<cv::Mat> rvecs, tvecs;
  DeviceCalibration out;
  out.rms_px = cv::calibrateCamera(objectPoints(views), imagePoints(views, device),
                                   cv::Size(width, height), k, d, rvecs, tvecs);
  out.intrinsics = intrinsicsOf(k, d, width, height);
  for (std::size_t i = 0; i < rvecs.size(); ++i)
    out.board_to_device.push_back(poseOf(rvecs[i], tvecs[i]));
  return out;
}

StereoCalibration opencvStereoCalibrate(const std::vector<BoardObservation>& views,
                                        int camera_width, int camera_height, int projector_width,
                                        int projector_height) {
  const CameraIntrinsics camera =
      opencvCalibrateDevice(views, Device::kCamera, camera_width, camera_height).intrinsics;
  const CameraIntrinsics projector =
      opencvCalibrateDevice(views, Device::kProjector, projector_width, projector_height)
          .intrinsics;
  cv::Mat kc = matrixOf(camera), dc = distortionOf(camera);
  cv::Mat kp = matrixOf(projector), dp = distortionOf(projector);
  cv::Mat r, t, e, f;
  StereoCalibration out;
  out.rms_px = cv::stereoCalibrate(
      objectPoints(views), imagePoints(views, Device::kCamera),
      imagePoints(views, Device::kProjector), kc, dc, kp, dp, cv::Size(camera_width, camera_height),
      r, t, e, f, cv::CALIB_USE_INTRINSIC_GUESS,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12));
  out.rig.camera = CameraModel::shared(intrinsicsOf(kc, dc, camera_width, camera_height));
  out.rig.projector.intrinsics = intrinsicsOf(kp, dp, projector_width, projector_height);
  cv::cv2eigen(r, out.rig.camera_to_projector.rotation);
  out.rig.camera_to_projector.translation = {t.at<double>(0), t.at<double>(1), t.at<double>(2)};
  return out;
}

}  // namespace gridscan::calib
