#include "drivers/camera_config.h"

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

}  // namespace gridscan::drivers
