#include "drivers/camera_config.h"

#include <string>

namespace gridscan::drivers {

std::string_view triggerModeName(TriggerMode mode) {
  switch (mode) {
    case TriggerMode::Software:
      return "software";
    case TriggerMode::Hardware:
      return "hardware";
    case TriggerMode::FreeRun:
      return "free-run";
  }
  return "?";
}

std::string_view triggerEdgeName(TriggerEdge edge) {
  switch (edge) {
    case TriggerEdge::Rising:
      return "rising";
    case TriggerEdge::Falling:
      return "falling";
  }
  return "?";
}

std::string regionText(const CameraConfig& c) {
  return std::to_string(c.width) + "x" + std::to_string(c.height) + " at (" +
         std::to_string(c.offset_x) + ", " + std::to_string(c.offset_y) + ")";
}

}  // namespace gridscan::drivers
