// DeviceContext: what a backend may borrow from whoever makes the devices. Today that is only the
// in-process virtual rig, which the "sim" camera and projector share. It is only declared here, so
// that drivers neither includes nor links the simulator.
#pragma once

namespace gridscan::sim {
class VirtualRig;
}

namespace gridscan::drivers {

struct DeviceContext {
  sim::VirtualRig* virtual_rig = nullptr;  // borrowed; must outlive the devices made with it
};

}  // namespace gridscan::drivers
