// The simulated turntable: a Stage that turns the scene a SimulatedProjector lights. The scene's
// views stand for the turntable's positions, every 360 / V degrees for a scene of V views (the
// `part` scene's 8 views are a full turn), so position k * 360 / V shows view k; another angle is
// one the simulation has no view for, an error. Its pose guess is the view's own camera pose,
// the simulator's truth. The projector may light a gridscan-simcam (a RemoteScreen): the view then
// travels with each show and run request, and `views` must be the poses of the simcam's scene.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/simulated_projector.h"
#include "drivers/stage.h"

namespace gridscan::drivers {

class SimulatedStage final : public Stage {
 public:
  // `projector` is borrowed and must outlive the stage; `views` are the scene's camera poses.
  SimulatedStage(std::string id, SimulatedProjector& projector, std::vector<Pose> views);

  std::optional<Pose> poseGuess() const override;

 private:
  void doMoveTo(double degrees) override;

  SimulatedProjector& projector_;
  std::vector<Pose> views_;
};

}  // namespace gridscan::drivers
