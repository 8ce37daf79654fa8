// OpenCV contrib peer of bench suite `grid`.
#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>

#include "bench/grid/peers.h"
#include "bench/timing.h"

namespace gridscan::bench {

double opencvFalsNormals(const OrganizedCloud& cloud, const CameraIntrinsics& camera, int reps,
                         std::vector<float>& normals, int& threads) {
  const cv::Mat points(cloud.height, cloud.width, CV_32FC3, const_cast<float*>(cloud.xyz.data()));
  const cv::Matx33f k(float(camera.fx), 0, float(camera.cx), 0, float(camera.fy), float(camera.cy),
                      0, 0, 1);
  cv::rgbd::RgbdNormals estimator(cloud.height, cloud.width, CV_32F, k, 5,
                                  cv::rgbd::RgbdNormals::RGBD_NORMALS_METHOD_FALS);
  estimator.initialize();  // its per-camera tables, built once
  threads = cv::getNumThreads();
  cv::Mat out;
  const double ms = medianMs(reps, [&] { estimator(points, out); });
  normals.resize(std::size_t(3) * std::size_t(cloud.width) * std::size_t(cloud.height));
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const cv::Vec3f n = out.at<cv::Vec3f>(v, u);
      for (int c = 0; c < 3; ++c)
        normals[3 * (std::size_t(v) * std::size_t(cloud.width) + std::size_t(u)) + std::size_t(c)] =
            n[c];
    }
  return ms;
}

}  // namespace gridscan::bench
