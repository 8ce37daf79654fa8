// Simulation: an in-process virtual rig for the "sim" devices, made by the simulated-devices
// backend when the program has it (drivers/sim), so that a program such as gridscand runs on the
// simulated rig without including or linking the simulator itself.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/device_context.h"
#include "pipeline/core/pose.h"
#include "pipeline/core/rig_model.h"

namespace gridscan::drivers {

struct SimulationSpec {
  std::string scene = "part";  // sim::namedScene spec
  int sensor_width = 0;        // 0: the default rig's sensor
  int sensor_height = 0;
};

struct Simulation {
  std::shared_ptr<sim::VirtualRig> rig;  // what DeviceContext::virtual_rig borrows
  RigModel model;                        // the rig's true geometry
  std::vector<Pose> views;               // camera_to_world of each of the scene's views
};

// Throws gridscan::Error naming the spec when the scene or the sensor is bad, or when this
// program has no simulated-devices backend.
Simulation makeSimulation(const SimulationSpec& spec);

using SimulationMaker = Simulation (*)(const SimulationSpec& spec);
// The simulated-devices backend's one static object; a second aborts the program at start.
struct SimulationRegistration {
  explicit SimulationRegistration(SimulationMaker make);
};

}  // namespace gridscan::drivers
