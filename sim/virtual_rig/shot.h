// Shot: everything one simulated frame depends on: what the projector shows, where the turntable
// stands, and the camera's settings. The in-process simulated camera and gridscan-simcam both
// describe their frames to the Imager this way.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "pipeline/core/pixel_format.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::sim {

struct Shot {
  std::shared_ptr<const PatternSequence> sequence;  // null until a projector loads one
  std::optional<int> pattern;  // std::nullopt: the projector is dark, only ambient light
  int view = 0;
  // The frame id: the same shot with the same seed renders the same noise, so a test can
  // re-render any frame it received.
  std::uint64_t noise_seed = 0;
  double exposure_us = 10000;
  double gain_db = 0;
  PixelFormat pixel_format = PixelFormat::Mono8;
  // The region of interest on the sensor.
  int offset_x = 0;
  int offset_y = 0;
  int width = 0;
  int height = 0;
};

}  // namespace gridscan::sim
