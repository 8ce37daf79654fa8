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
  // Depth in metres, the unit of its defaults (depths 0 to 4 m, maxDepthDiff 0.07 m): given
  // millimetres with the limits scaled, compute() reports a failure.
  const cv::Mat source = cv::Mat(h, w, CV_32FC1, const_cast<float*>(source_depth.data())) / 1000;
  const cv::Mat target = cv::Mat(h, w, CV_32FC1, const_cast<float*>(target_depth.data())) / 1000;
  const cv::Mat source_mask = source == source, target_mask = target == target;  // not NaN
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  cv::Mat start(4, 4, CV_64FC1);
  for (int i = 0; i < 16; ++i)
    start.at<double>(i / 4, i % 4) = init[std::size_t(i)] / (i % 4 == 3 && i < 12 ? 1000 : 1);
  cv::rgbd::ICPOdometry odometry(k);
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
