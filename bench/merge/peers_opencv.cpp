// OpenCV contrib peer of bench suite `merge`.
#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>

#include "bench/merge/peers.h"
#include "bench/timing.h"

namespace gridscan::bench {

double opencvIcpOdometry(const std::vector<float>& source_depth,
                         const std::vector<float>& target_depth, const CameraIntrinsics& camera,
                         const Matrix4& init, int reps, Matrix4& result, bool& converged,
                         int& threads) {
  const int w = camera.width, h = camera.height;
  const cv::Mat source(h, w, CV_32FC1, const_cast<float*>(source_depth.data()));
  const cv::Mat target(h, w, CV_32FC1, const_cast<float*>(target_depth.data()));
  const cv::Mat source_mask = source == source, target_mask = target == target;  // not NaN
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Mat start(4, 4, CV_64FC1, const_cast<double*>(init.data()));
  cv::rgbd::ICPOdometry odometry(k, 100.0f, 1000.0f, 70.0f);
  threads = cv::getNumThreads();
  cv::Mat rt;
  const double ms = medianMs(reps, [&] {
    converged =
        odometry.compute(cv::Mat(), source, source_mask, cv::Mat(), target, target_mask, rt, start);
  });
  for (int i = 0; i < 16; ++i)
    result[std::size_t(i)] = rt.at<double>(i / 4, i % 4) * (i % 4 == 3 && i < 12 ? 1000 : 1);
  return ms;
}

}  // namespace gridscan::bench
