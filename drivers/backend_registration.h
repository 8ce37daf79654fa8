// How a backend joins the factory: one static object in its folder, for example
//
//   const drivers::CameraRegistration kRegistration{"aravis", makeAravisCamera, listAravisCameras};
//
// Nothing refers to that object, so a program links the backend's target whole
// (gridscan_link_backends in cmake/GridscanBackends.cmake) to keep it. A program has exactly the
// backends it links.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "drivers/camera.h"
#include "drivers/device_context.h"
#include "drivers/factory.h"
#include "drivers/projector.h"
#include "drivers/stage.h"

namespace gridscan::drivers {

// Makes a device from the URI's argument (what follows "<backend>:", empty without it); throws
// gridscan::Error naming the device when the argument is bad or the device does not open.
using CameraMaker = std::unique_ptr<Camera> (*)(std::string_view argument,
                                                const DeviceContext& context);
using ProjectorMaker = std::unique_ptr<Projector> (*)(std::string_view argument,
                                                      const DeviceContext& context);
using StageMaker = std::unique_ptr<Stage> (*)(std::string_view argument,
                                              const DeviceContext& context);

// The cameras the backend finds attached now; throws gridscan::Error when it cannot look.
using CameraLister = std::vector<CameraInfo> (*)(const DeviceContext& context);

// `name` must be a string literal (it is kept) and unique among the program's backends of its
// kind; a second backend of one name aborts the program at start.
struct CameraRegistration {
  // `list` may be null for a backend that cannot enumerate its devices.
  CameraRegistration(std::string_view name, CameraMaker make, CameraLister list = nullptr);
};
struct ProjectorRegistration {
  ProjectorRegistration(std::string_view name, ProjectorMaker make);
};
struct StageRegistration {
  StageRegistration(std::string_view name, StageMaker make);
};

}  // namespace gridscan::drivers
