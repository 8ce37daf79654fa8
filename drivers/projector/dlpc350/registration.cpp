// The DLPC350 backend joins the factory: "dlpc350:[<bus>-<port>][?<options>]" (dlpc350_uri.h).
#include "drivers/backend_registration.h"
#include "drivers/projector/dlpc350/dlpc350_projector.h"

namespace gridscan::drivers {
namespace {

std::unique_ptr<Projector> makeDlpc350Projector(std::string_view argument, const DeviceContext&) {
  return std::make_unique<dlpc350::Dlpc350Projector>(argument);
}

const ProjectorRegistration kRegistration{"dlpc350", makeDlpc350Projector};

}  // namespace
}  // namespace gridscan::drivers
