// CameraConfig: what a caller asks of a camera before it starts.
#pragma once

#include <string>
#include <string_view>

#include "pipeline/core/pixel_format.h"

namespace gridscan::drivers {

enum class TriggerMode {
  Software,  // one frame per Camera::trigger()
  Hardware,  // one frame per edge on an input line (a projector's trigger out, a GPIO)
  FreeRun,   // frames at the device's own rate
};

std::string_view triggerModeName(TriggerMode mode);

// Which edge of the trigger line's signal starts an exposure (GenICam TriggerActivation).
enum class TriggerEdge {
  Rising,   // RisingEdge: a projector's trigger out goes high as the pattern appears
  Falling,  // FallingEdge
};

// "rising" or "falling".
std::string_view triggerEdgeName(TriggerEdge edge);

struct CameraConfig {
  // The region of interest on the sensor; offset plus size must fit it. A region smaller than the
  // sensor moves the principal point by the offset.
  int offset_x = 0;
  int offset_y = 0;
  int width = 0;
  int height = 0;
  PixelFormat pixel_format = PixelFormat::Mono8;
  double exposure_us = 10000;
  // The device's Gain: dB by the GenICam SFNC; devices that only offer GainRaw take raw units.
  double gain = 0;
  TriggerMode trigger_mode = TriggerMode::Software;
  // Hardware mode: the device input the projector's trigger is wired to (Line0 on many GigE
  // cameras, Line1 on others).
  std::string trigger_line = "Line0";
  // Hardware mode: the edge of the line's signal that triggers.
  TriggerEdge trigger_edge = TriggerEdge::Rising;

  bool operator==(const CameraConfig&) const = default;
};

// The region for messages: "640x480 at (16, 8)".
std::string regionText(const CameraConfig& config);

}  // namespace gridscan::drivers
