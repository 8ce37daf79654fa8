// DeviceContext: what a backend may borrow from whoever makes the devices. Today that is only the
// in-process simulated rig, which the "sim" camera and projector share.
#pragma once

namespace gridscan::drivers {

class SimRigState;

struct DeviceContext {
  SimRigState* sim_rig = nullptr;  // borrowed; must outlive the devices made with it
};

}  // namespace gridscan::drivers
