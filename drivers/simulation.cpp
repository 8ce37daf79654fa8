#include "drivers/simulation.h"

#include <cstdio>
#include <cstdlib>

#include "pipeline/core/error.h"

namespace gridscan::drivers {
namespace {

// A function-local static: the registration runs during static initialisation.
SimulationMaker& maker() {
  static SimulationMaker make = nullptr;
  return make;
}

}  // namespace

SimulationRegistration::SimulationRegistration(SimulationMaker make) {
  if (maker()) {
    std::fprintf(stderr, "gridscan: two simulation backends are registered\n");
    std::abort();
  }
  maker() = make;
}

Simulation makeSimulation(const SimulationSpec& spec) {
  if (!maker())
    throw Error("simulation '" + spec.scene +
                "': this program has no simulated devices (built without GRIDSCAN_WITH_SIMULATOR)");
  return maker()(spec);
}

}  // namespace gridscan::drivers
