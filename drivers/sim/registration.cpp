// The simulated devices' factory entries: "sim" for the in-process camera, projector and stage on
// the context's virtual rig, "simcam:<address>[:<port>]" for the projector of a gridscan-simcam
// process.
#include <charconv>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/backend_registration.h"
#include "drivers/sim/simulated_camera.h"
#include "drivers/sim/simulated_projector.h"
#include "drivers/sim/simulated_stage.h"
#include "pipeline/core/error.h"
#include "sim/virtual_rig/control_protocol.h"
#include "sim/virtual_rig/remote_screen.h"
#include "sim/virtual_rig/virtual_rig.h"

namespace gridscan::drivers {
namespace {

std::unique_ptr<Camera> makeSimulatedCamera(std::string_view argument,
                                            const DeviceContext& context) {
  if (!argument.empty())
    throw Error("camera 'sim:" + std::string(argument) +
                "': the simulated camera takes no argument");
  if (!context.virtual_rig)
    throw Error("camera 'sim': no virtual rig to image (DeviceContext::virtual_rig is not set)");
  return std::make_unique<SimulatedCamera>("sim", *context.virtual_rig);
}

// The in-process camera is attached exactly when there is a virtual rig to image.
std::vector<CameraInfo> listSimulatedCameras(const DeviceContext& context) {
  if (!context.virtual_rig) return {};
  const sim::Imager& imager = context.virtual_rig->imager();
  CameraInfo info;
  info.uri = "sim";
  info.model = "gridscan simulated camera";
  info.serial = "sim";
  for (const PixelFormat f : {PixelFormat::Mono8, PixelFormat::Mono12, PixelFormat::Mono16})
    info.pixel_formats.emplace_back(pixelFormatName(f));
  info.sensor = {imager.width(), imager.height()};
  return {info};
}

std::unique_ptr<Projector> makeSimulatedProjector(std::string_view argument,
                                                  const DeviceContext& context) {
  if (!argument.empty())
    throw Error(
        "projector 'sim:" + std::string(argument) +
        "': the simulated projector takes no argument (for a simcam process: simcam:<address>)");
  if (!context.virtual_rig)
    throw Error("projector 'sim': no virtual rig to light (DeviceContext::virtual_rig is not set)");
  return std::make_unique<SimulatedProjector>("sim", *context.virtual_rig);
}

std::unique_ptr<Projector> makeSimcamProjector(std::string_view argument, const DeviceContext&) {
  const std::string uri = "simcam:" + std::string(argument);
  const std::size_t colon = argument.find(':');
  const std::string address(argument.substr(0, colon));
  int port = sim::control::kDefaultPort;
  if (colon != std::string_view::npos) {
    const std::string_view digits = argument.substr(colon + 1);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), port);
    if (ec != std::errc() || end != digits.data() + digits.size())
      throw Error("projector '" + uri + "': '" + std::string(digits) + "' is not a port number");
  }
  if (address.empty()) throw Error("projector '" + uri + "': needs the simcam's address");
  try {
    return std::make_unique<SimulatedProjector>(uri,
                                                std::make_unique<sim::RemoteScreen>(address, port));
  } catch (const Error& e) {
    throw Error("projector '" + uri + "': " + e.what());
  }
}

std::unique_ptr<Stage> makeSimulatedStage(std::string_view argument, const DeviceContext& context) {
  if (!argument.empty())
    throw Error("stage 'sim:" + std::string(argument) + "': the simulated stage takes no argument");
  auto* projector = dynamic_cast<SimulatedProjector*>(context.projector);
  if (!projector || !context.virtual_rig)
    throw Error(
        "stage 'sim': it turns the simulated scene, so the projector must be 'sim' or "
        "'simcam:<address>', and the views' poses come from the virtual rig "
        "(DeviceContext::projector and virtual_rig)");
  return std::make_unique<SimulatedStage>("sim", *projector,
                                          context.virtual_rig->imager().scene().views);
}

const CameraRegistration kCamera{"sim", makeSimulatedCamera, listSimulatedCameras};
const ProjectorRegistration kProjector{"sim", makeSimulatedProjector};
const ProjectorRegistration kSimcamProjector{"simcam", makeSimcamProjector};
const StageRegistration kStage{"sim", makeSimulatedStage};

}  // namespace
}  // namespace gridscan::drivers
