#include "drivers/sim/simulated_stage.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::drivers {

SimulatedStage::SimulatedStage(std::string id, SimulatedProjector& projector,
                               std::vector<Pose> views)
    : Stage(std::move(id)), projector_(projector), views_(std::move(views)) {
  if (views_.empty()) throw Error(this->id() + ": the scene has no views");
}

void SimulatedStage::doMoveTo(double degrees) {
  const double step = 360.0 / double(views_.size());
  const double k = std::round(degrees / step);
  if (std::abs(degrees - k * step) > 1e-6) {
    char text[200];
    std::snprintf(text, sizeof text,
                  ": %.6g degrees is not one of the scene's %zu turntable positions (every %.6g "
                  "degrees)",
                  degrees, views_.size(), step);
    throw Error(id() + text);
  }
  projector_.setView(int(k) % int(views_.size()));
}

std::optional<Pose> SimulatedStage::poseGuess() const {
  return views_[std::size_t(projector_.view())];
}

}  // namespace gridscan::drivers
