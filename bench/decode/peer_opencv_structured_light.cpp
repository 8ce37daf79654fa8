#include "bench/decode/peer_opencv_structured_light.h"

#include <algorithm>
#include <chrono>
#include <opencv2/core.hpp>
#include <opencv2/structured_light/sinusoidalpattern.hpp>

#include "bench/timing.h"

namespace gridscan::bench {

OpencvStructuredLightTimes opencvSinusoidalPsp(const std::array<const std::uint8_t*, 3>& images,
                                               int width, int height, int projector_width,
                                               int projector_height, int periods, float shift,
                                               int reps, std::vector<float>& unwrapped) {
  auto params = cv::makePtr<cv::structured_light::SinusoidalPattern::Params>();
  params->width = projector_width;
  params->height = projector_height;
  params->nbrOfPeriods = periods;
  params->shiftValue = shift;
  params->methodId = cv::structured_light::PSP;
  params->horizontal = false;
  params->setMarkers = false;
  const cv::Ptr<cv::structured_light::SinusoidalPattern> pattern =
      cv::structured_light::SinusoidalPattern::create(params);
  // Its functions cast their arguments to std::vector<cv::Mat> and cv::Mat, so they get exactly
  // those. The images wrap our frames (no copy; OpenCV only reads them).
  std::vector<cv::Mat> frames;
  for (const std::uint8_t* image : images)
    frames.emplace_back(height, width, CV_8UC1, const_cast<std::uint8_t*>(image));
  const cv::Size camera_size(width, height);

  OpencvStructuredLightTimes times;
  times.threads = cv::getNumThreads();
  std::vector<double> total, phase_map, unwrap, cpu;
  auto process_cpu_ms = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
  };
  cv::Mat unwrapped_map, shadow_mask;
  for (int rep = 0; rep <= reps; ++rep) {  // rep 0 is the warm-up
    cv::Mat wrapped, mask, result;         // fresh outputs, as each new patch would have
    const double cpu0 = process_cpu_ms();
    const auto start = std::chrono::steady_clock::now();
    pattern->computePhaseMap(frames, wrapped, mask);
    const double phase_ms = elapsedMs(start);
    const auto unwrap_start = std::chrono::steady_clock::now();
    pattern->unwrapPhaseMap(wrapped, result, camera_size, mask);
    const double unwrap_ms = elapsedMs(unwrap_start);
    const double total_ms = elapsedMs(start);
    const double cpu_ms = process_cpu_ms() - cpu0;
    if (rep == 0) continue;
    total.push_back(total_ms);
    phase_map.push_back(phase_ms);
    unwrap.push_back(unwrap_ms);
    cpu.push_back(cpu_ms);
    unwrapped_map = result;
    shadow_mask = mask;
  }
  times.total_ms = median(total);
  times.phase_map_ms = median(phase_map);
  times.unwrap_ms = median(unwrap);
  times.cpu_ms = median(cpu);
  times.lit = std::size_t(cv::countNonZero(shadow_mask));
  unwrapped.assign(std::size_t(width) * std::size_t(height), 0.0f);
  if (unwrapped_map.type() == CV_32FC1 && unwrapped_map.isContinuous() &&
      unwrapped_map.total() == unwrapped.size())
    std::copy_n(unwrapped_map.ptr<float>(), unwrapped.size(), unwrapped.begin());
  return times;
}

}  // namespace gridscan::bench
