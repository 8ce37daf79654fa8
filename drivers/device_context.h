// DeviceContext: what a backend may borrow from whoever makes the devices: the in-process virtual
// rig, which the "sim" camera and projector share (only declared here, so that drivers neither
// includes nor links the simulator), and for a stage the rig's projector (the simulated stage turns
// the scene that the simulated projector lights).
#pragma once

namespace gridscan::sim {
class VirtualRig;
}

namespace gridscan::drivers {

class Projector;

struct DeviceContext {
  sim::VirtualRig* virtual_rig = nullptr;  // borrowed; must outlive the devices made with it
  Projector* projector = nullptr;          // borrowed; must outlive a stage made with it
};

}  // namespace gridscan::drivers
