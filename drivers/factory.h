// Makes cameras and projectors from the URIs configs name them by: "<backend>" or
// "<backend>:<argument>". The backends are those built into the program (docs/drivers.md lists
// them and their arguments):
//
//   cameras     sim                         the in-process simulated camera (on the context's
//                                           virtual_rig)
//               aravis:<device-id>[?<opts>] a GigE Vision or USB3 Vision camera through Aravis,
//                                           gridscan-simcam included; <device-id> as Aravis takes
//                                           it (IP address or vendor-model-serial), empty: first;
//                                           options: drivers/camera/aravis/aravis_options.h
//               v4l2:<device>[?format=<f>]  a V4L2 capture device: /dev/videoN, or a card name or
//                                           bus info as VIDIOC_QUERYCAP reports it
//   projectors  sim                         the in-process simulated projector (on the context's
//                                           virtual_rig)
//               simcam:<address>[:<port>]   the simulated projector of a gridscan-simcam process
//               gpio:<line>[?<opts>]        a projector that a GPIO line triggers (libgpiod);
//                                           <line> is <chip>:<offset> or a line name; options:
//                                           active-low, width=, period=, input=<line>,
//                                           input-active-low (drivers/projector/gpio/gpio_uri.h)
//   stages      sim                         the simulated turntable: turns the scene that the
//                                           context's projector (sim, or simcam: a
//                                           gridscan-simcam's) lights; its pose guesses are the
//                                           views of the context's virtual rig
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/camera.h"
#include "drivers/device_context.h"
#include "drivers/projector.h"
#include "drivers/stage.h"

namespace gridscan::drivers {

// Throw gridscan::Error naming the URI: a backend this program lacks (listing those it has), a bad
// argument, or the backend's own failure to open the device.
std::unique_ptr<Camera> makeCamera(std::string_view uri, const DeviceContext& context = {});
std::unique_ptr<Projector> makeProjector(std::string_view uri, const DeviceContext& context = {});
std::unique_ptr<Stage> makeStage(std::string_view uri, const DeviceContext& context = {});

// A camera that a backend found attached, as `gridscan devices` lists it.
struct CameraInfo {
  std::string uri;  // what makeCamera() takes to open this camera
  std::string model;
  std::string serial;
  std::vector<std::string> pixel_formats;  // those the backend can deliver, by PixelFormat name
  SensorSize sensor;
};

// Every backend's attached cameras, backend by backend in name order. A backend that fails to
// look (a driver error, a device that stops answering mid-listing) does not hide the others:
// its error is one line of `problems`, naming the backend.
struct CameraListing {
  std::vector<CameraInfo> cameras;
  std::vector<std::string> problems;
};
CameraListing listCameras(const DeviceContext& context = {});

// The backends built into this program, by name, sorted.
std::vector<std::string> cameraBackends();
std::vector<std::string> projectorBackends();
std::vector<std::string> stageBackends();

}  // namespace gridscan::drivers
