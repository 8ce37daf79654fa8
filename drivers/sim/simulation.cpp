// The simulated-devices backend's simulation maker: a virtual rig of the default rig spec (its
// sensor resized when asked) on a named scene, for programs that run on the simulated rig.
#include <memory>

#include "drivers/simulation.h"
#include "pipeline/core/error.h"
#include "sim/rig_spec.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/virtual_rig.h"

namespace gridscan::drivers {
namespace {

Simulation makeVirtualRig(const SimulationSpec& spec) {
  try {
    sim::RigSpec rig;
    if (spec.sensor_width > 0 || spec.sensor_height > 0)
      rig = sim::withSensor(rig, spec.sensor_width, spec.sensor_height);
    sim::Scene scene = sim::namedScene(spec.scene);
    Simulation simulation;
    simulation.views = scene.views;
    simulation.model = rig.model();
    simulation.rig = std::make_shared<sim::VirtualRig>(rig, std::move(scene));
    return simulation;
  } catch (const Error& e) {
    throw Error("simulation '" + spec.scene + "': " + e.what());
  }
}

const SimulationRegistration kSimulation{makeVirtualRig};

}  // namespace
}  // namespace gridscan::drivers
