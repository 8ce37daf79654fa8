// What the backend finds out about devices before it streams: which node a URI names, the sensor
// size, the frame sizes and intervals a format offers.
#pragma once

#include <linux/videodev2.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/camera.h"
#include "drivers/camera/v4l2/device_node.h"
#include "drivers/camera/v4l2/device_uri.h"

namespace gridscan::drivers::v4l2 {

// The node's path: the URI's own, or the one capture node whose card name or bus info is the URI's
// device. Throws gridscan::Error starting with `id` when none or several match, listing the nodes.
std::string findDevice(const DeviceUri& uri, const std::string& id);

// Where the device crops (VIDIOC_G_SELECTION answers for the crop bounds), the bounds.
std::optional<v4l2_rect> cropBounds(const DeviceNode& node);

// The crop bounds where the device crops; otherwise the largest discrete frame size of any of
// `fourccs`, or the current format's size where the device offers only stepwise or continuous
// sizes.
SensorSize sensorSize(const DeviceNode& node, const std::vector<std::uint32_t>& fourccs);

// "320x180, 640x360" (discrete) or "16x16 .. 16384x8640 in steps of 2x2", for messages.
std::string frameSizesText(const DeviceNode& node, std::uint32_t fourcc);

// The shortest frame interval the device offers for the format and size; std::nullopt when it does
// not enumerate intervals.
std::optional<v4l2_fract> shortestInterval(const DeviceNode& node, std::uint32_t fourcc, int width,
                                           int height);

}  // namespace gridscan::drivers::v4l2
