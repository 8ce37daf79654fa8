#include "drivers/factory.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "drivers/backend_registration.h"
#include "pipeline/core/error.h"

namespace gridscan::drivers {
namespace {

template <typename Maker>
struct Backend {
  std::string_view name;
  Maker make;
  CameraLister list = nullptr;  // cameras only
};

// Function-local statics: registrations run during static initialisation, in no set order, so
// the tables must exist before the first of them.
template <typename Maker>
std::vector<Backend<Maker>>& backends() {
  static std::vector<Backend<Maker>> table;
  return table;
}

template <typename Maker>
void add(std::string_view kind, std::string_view name, Maker make, CameraLister list = nullptr) {
  auto& table = backends<Maker>();
  for (const auto& b : table)
    if (b.name == name) {
      // Before main(), so there is no caller to throw to.
      std::fprintf(stderr, "gridscan: two %.*s backends are named '%.*s'\n", int(kind.size()),
                   kind.data(), int(name.size()), name.data());
      std::abort();
    }
  table.push_back({name, make, list});
  std::sort(table.begin(), table.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
}

template <typename Maker>
std::vector<std::string> names() {
  std::vector<std::string> out;
  for (const auto& backend : backends<Maker>()) out.emplace_back(backend.name);
  return out;
}

template <typename Maker>
auto make(std::string_view kind, std::string_view uri, const DeviceContext& context) {
  const std::size_t colon = uri.find(':');
  const std::string_view name = uri.substr(0, colon);
  const std::string_view argument =
      colon == std::string_view::npos ? std::string_view{} : uri.substr(colon + 1);
  for (const auto& backend : backends<Maker>())
    if (backend.name == name) return backend.make(argument, context);
  std::string built;
  for (const std::string& n : names<Maker>()) built += (built.empty() ? "" : ", ") + n;
  throw Error(std::string(kind) + " '" + std::string(uri) + "': this program has no backend '" +
              std::string(name) + "' (it has: " + (built.empty() ? "none" : built) + ")");
}

}  // namespace

CameraRegistration::CameraRegistration(std::string_view name, CameraMaker make, CameraLister list) {
  add("camera", name, make, list);
}

ProjectorRegistration::ProjectorRegistration(std::string_view name, ProjectorMaker make) {
  add("projector", name, make);
}

StageRegistration::StageRegistration(std::string_view name, StageMaker make) {
  add("stage", name, make);
}

std::unique_ptr<Camera> makeCamera(std::string_view uri, const DeviceContext& context) {
  return make<CameraMaker>("camera", uri, context);
}

std::unique_ptr<Projector> makeProjector(std::string_view uri, const DeviceContext& context) {
  return make<ProjectorMaker>("projector", uri, context);
}

std::unique_ptr<Stage> makeStage(std::string_view uri, const DeviceContext& context) {
  return make<StageMaker>("stage", uri, context);
}

CameraListing listCameras(const DeviceContext& context) {
  CameraListing out;
  for (const auto& backend : backends<CameraMaker>()) {
    if (!backend.list) continue;
    try {
      for (CameraInfo& info : backend.list(context)) out.cameras.push_back(std::move(info));
    } catch (const Error& e) {
      out.problems.push_back("backend '" + std::string(backend.name) + "': " + e.what());
    }
  }
  return out;
}

std::vector<std::string> cameraBackends() {
  return names<CameraMaker>();
}

std::vector<std::string> projectorBackends() {
  return names<ProjectorMaker>();
}

std::vector<std::string> stageBackends() {
  return names<StageMaker>();
}

}  // namespace gridscan::drivers
