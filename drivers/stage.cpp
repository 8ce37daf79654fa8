#include "drivers/stage.h"

#include <cmath>

#include "pipeline/core/error.h"

namespace gridscan::drivers {

void Stage::moveTo(double degrees) {
  if (!std::isfinite(degrees))
    throw Error(id_ + ": cannot move to " + std::to_string(degrees) + " degrees");
  double angle = std::fmod(degrees, 360.0);
  if (angle < 0) angle += 360.0;
  doMoveTo(angle);
  position_ = angle;
}

}  // namespace gridscan::drivers
