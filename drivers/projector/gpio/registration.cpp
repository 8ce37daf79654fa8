// The GPIO backend joins the factory: "gpio:<line>[?<options>]" (gpio_uri.h).
#include "drivers/backend_registration.h"
#include "drivers/projector/gpio/gpio_projector.h"

namespace gridscan::drivers {
namespace {

std::unique_ptr<Projector> makeGpioProjector(std::string_view argument, const DeviceContext&) {
  return std::make_unique<gpio::GpioProjector>(argument);
}

const ProjectorRegistration kRegistration{"gpio", makeGpioProjector};

}  // namespace
}  // namespace gridscan::drivers
