#include "drivers/factory.h"

#include <string>

#include "drivers/camera/aravis/aravis_camera.h"
#include "drivers/camera/sim/simulated_camera.h"
#include "drivers/projector/sim/simulated_projector.h"
#include "pipeline/core/error.h"

namespace gridscan::drivers {
namespace {

template <typename Device>
struct Backend {
  std::string_view name;
  std::unique_ptr<Device> (*make)(std::string_view argument, const DeviceContext& context);
};

constexpr Backend<Camera> kCameraBackends[] = {
    {"sim", makeSimulatedCamera},
    {"aravis", makeAravisCamera},
};

constexpr Backend<Projector> kProjectorBackends[] = {
    {"sim", makeSimulatedProjector},
    {"simcam", makeSimcamProjector},
};

template <typename Device, std::size_t N>
std::unique_ptr<Device> make(const Backend<Device> (&backends)[N], std::string_view kind,
                             std::string_view uri, const DeviceContext& context) {
  const std::size_t colon = uri.find(':');
  const std::string_view name = uri.substr(0, colon);
  const std::string_view argument =
      colon == std::string_view::npos ? std::string_view{} : uri.substr(colon + 1);
  std::string known;
  for (const auto& backend : backends) {
    if (backend.name == name) return backend.make(argument, context);
    known += (known.empty() ? "" : ", ") + std::string(backend.name);
  }
  throw Error(std::string(kind) + " '" + std::string(uri) + "': unknown backend '" +
              std::string(name) + "' (known: " + known + ")");
}

template <typename Device, std::size_t N>
std::vector<std::string> names(const Backend<Device> (&backends)[N]) {
  std::vector<std::string> out;
  for (const auto& backend : backends) out.emplace_back(backend.name);
  return out;
}

}  // namespace

std::unique_ptr<Camera> makeCamera(std::string_view uri, const DeviceContext& context) {
  return make(kCameraBackends, "camera", uri, context);
}

std::unique_ptr<Projector> makeProjector(std::string_view uri, const DeviceContext& context) {
  return make(kProjectorBackends, "projector", uri, context);
}

std::vector<std::string> cameraBackends() {
  return names(kCameraBackends);
}
std::vector<std::string> projectorBackends() {
  return names(kProjectorBackends);
}

}  // namespace gridscan::drivers
