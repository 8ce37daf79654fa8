// The V4L2 backend joins the factory: the maker, and the lister of every capture node.
#include <linux/videodev2.h>

#include "drivers/backend_registration.h"
#include "drivers/camera/v4l2/device_lookup.h"
#include "drivers/camera/v4l2/device_node.h"
#include "drivers/camera/v4l2/formats.h"
#include "drivers/camera/v4l2/v4l2_camera.h"

namespace gridscan::drivers {
namespace {

std::unique_ptr<Camera> makeV4l2Camera(std::string_view argument, const DeviceContext&) {
  return std::make_unique<v4l2::V4l2Camera>(argument);
}

// Every capture node, described without configuring it: a device another program streams from is
// listed too. Nodes that are no capture device (outputs, metadata) are left out.
std::vector<CameraInfo> listV4l2Cameras(const DeviceContext&) {
  std::vector<CameraInfo> out;
  for (const std::string& path : v4l2::videoNodes()) {
    const v4l2::DeviceNode node(path, "v4l2:" + path);
    const v4l2_capability cap = node.capability();
    if (!v4l2::DeviceNode::canCapture(cap)) continue;
    std::vector<std::uint32_t> usable;
    for (const std::uint32_t f : node.formats())
      if (v4l2::deliveredAs(f)) usable.push_back(f);
    if (usable.empty()) continue;
    out.push_back(CameraInfo{node.id(), v4l2::DeviceNode::card(cap), v4l2::DeviceNode::busInfo(cap),
                             v4l2::deliverablePixelFormats(usable),
                             v4l2::sensorSize(node, usable)});
  }
  return out;
}

const CameraRegistration kRegistration{"v4l2", makeV4l2Camera, listV4l2Cameras};

}  // namespace
}  // namespace gridscan::drivers
