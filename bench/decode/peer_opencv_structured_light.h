// The OpenCV contrib peer of bench suite `decode`, behind a plain-array interface in its own
// translation unit (built only with GRIDSCAN_BENCH_PEERS), so OpenCV's headers never meet
// gridscan's.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace gridscan::bench {

struct OpencvStructuredLightTimes {
  double total_ms = 0;      // median of computePhaseMap + unwrapPhaseMap, one call after another
  double phase_map_ms = 0;  // median of computePhaseMap alone (its DFT filtering and atan2)
  double unwrap_ms = 0;
  double cpu_ms = 0;    // median CPU time of the process over the two calls (all threads)     //
                        // median of unwrapPhaseMap alone (HistogramPhaseUnwrapping)
  int threads = 0;      // cv::getNumThreads()
  std::size_t lit = 0;  // pixels in its shadow mask
};

// cv::structured_light::SinusoidalPattern, methodId PSP (three phase-shifted images), for a
// projector of projector_width x projector_height with `periods` fringe periods across it and a
// phase shift of `shift` radians between the images: computePhaseMap (the wrapped phase and the
// shadow mask) then unwrapPhaseMap (its spatial histogram unwrapping) on three 8-bit camera images
// of width x height, row-major. Only the two calls are timed, as the median of `reps` runs after
// one warm-up; the unwrapped (relative) phase of the last run goes to `unwrapped`.
OpencvStructuredLightTimes opencvSinusoidalPsp(const std::array<const std::uint8_t*, 3>& images,
                                               int width, int height, int projector_width,
                                               int projector_height, int periods, float shift,
                                               int reps, std::vector<float>& unwrapped);

}  // namespace gridscan::bench
