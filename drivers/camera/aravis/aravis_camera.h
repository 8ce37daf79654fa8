// The Aravis backend: GigE Vision and USB3 Vision cameras through Aravis 0.8, and gridscan-simcam.
#pragma once

#include <memory>
#include <string_view>

#include "drivers/camera.h"
#include "drivers/device_context.h"

namespace gridscan::drivers {

// The factory's "aravis:<device-id>": opens the device as Aravis names them, an IP address
// ("127.0.0.1") or "<vendor>-<model>-<serial>" as arv-tool lists them, empty for the first device
// found, and configures it as Camera::config() documents. Throws gridscan::Error when no such
// device answers or it lacks a feature the interface needs. Needs nothing from the context.
std::unique_ptr<Camera> makeAravisCamera(std::string_view device_id, const DeviceContext& context);

}  // namespace gridscan::drivers
