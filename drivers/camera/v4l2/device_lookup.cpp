#include "drivers/camera/v4l2/device_lookup.h"

#include <cerrno>

#include "pipeline/core/error.h"

namespace gridscan::drivers::v4l2 {
namespace {

// Calls `each` with every frame size of `fourcc` until it returns false.
template <typename Each>
void forFrameSizes(const DeviceNode& node, std::uint32_t fourcc, Each each) {
  v4l2_frmsizeenum size{};
  size.pixel_format = fourcc;
  for (size.index = 0; node.tryIoctl(VIDIOC_ENUM_FRAMESIZES, &size) == 0; ++size.index)
    if (!each(size)) return;
}

}  // namespace

std::string findDevice(const DeviceUri& uri, const std::string& id) {
  if (uri.isPath()) return uri.device;
  std::vector<std::string> matches;
  std::string found;
  for (const std::string& path : videoNodes()) {
    std::optional<DeviceNode> node;
    try {
      node.emplace(path, id);
    } catch (const Error&) {
      continue;  // a node that does not open now (busy, no permission) names no device here
    }
    v4l2_capability cap{};
    if (node->tryIoctl(VIDIOC_QUERYCAP, &cap) != 0 || !DeviceNode::canCapture(cap)) continue;
    const std::string card = DeviceNode::card(cap);
    const std::string bus = DeviceNode::busInfo(cap);
    found += (found.empty() ? "" : "; ") + path + " '" + card + "' at " + bus;
    if (card == uri.device || bus == uri.device) matches.push_back(path);
  }
  if (matches.size() == 1) return matches.front();
  if (matches.empty())
    throw Error(id + ": no capture device has the card name or bus info '" + uri.device +
                "' (found: " + (found.empty() ? "none" : found) + ")");
  std::string paths;
  for (const std::string& m : matches) paths += (paths.empty() ? "" : ", ") + m;
  throw Error(id + ": '" + uri.device + "' names several capture devices (" + paths +
              "); name one by its path");
}

std::optional<v4l2_rect> cropBounds(const DeviceNode& node) {
  v4l2_selection selection{};
  selection.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  selection.target = V4L2_SEL_TGT_CROP_BOUNDS;
  if (node.tryIoctl(VIDIOC_G_SELECTION, &selection) != 0) return std::nullopt;
  return selection.r;
}

SensorSize sensorSize(const DeviceNode& node, const std::vector<std::uint32_t>& fourccs) {
  if (const std::optional<v4l2_rect> bounds = cropBounds(node))
    return {int(bounds->width), int(bounds->height)};
  SensorSize best;
  for (const std::uint32_t fourcc : fourccs)
    forFrameSizes(node, fourcc, [&](const v4l2_frmsizeenum& size) {
      if (size.type != V4L2_FRMSIZE_TYPE_DISCRETE) return false;
      const int w = int(size.discrete.width), h = int(size.discrete.height);
      if (std::int64_t(w) * h > std::int64_t(best.width) * best.height) best = {w, h};
      return true;
    });
  if (best.width > 0) return best;
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  node.ioctl(VIDIOC_G_FMT, &format, "VIDIOC_G_FMT");
  return {int(format.fmt.pix.width), int(format.fmt.pix.height)};
}

std::string frameSizesText(const DeviceNode& node, std::uint32_t fourcc) {
  std::string out;
  forFrameSizes(node, fourcc, [&](const v4l2_frmsizeenum& size) {
    if (size.type == V4L2_FRMSIZE_TYPE_DISCRETE) {
      out += (out.empty() ? "" : ", ") + std::to_string(size.discrete.width) + "x" +
             std::to_string(size.discrete.height);
      return true;
    }
    const v4l2_frmsize_stepwise& s = size.stepwise;
    out = std::to_string(s.min_width) + "x" + std::to_string(s.min_height) + " .. " +
          std::to_string(s.max_width) + "x" + std::to_string(s.max_height) + " in steps of " +
          std::to_string(s.step_width) + "x" + std::to_string(s.step_height);
    return false;
  });
  return out.empty() ? "no sizes listed" : out;
}

std::optional<v4l2_fract> shortestInterval(const DeviceNode& node, std::uint32_t fourcc, int width,
                                           int height) {
  std::optional<v4l2_fract> best;
  v4l2_frmivalenum interval{};
  interval.pixel_format = fourcc;
  interval.width = std::uint32_t(width);
  interval.height = std::uint32_t(height);
  for (interval.index = 0; node.tryIoctl(VIDIOC_ENUM_FRAMEINTERVALS, &interval) == 0;
       ++interval.index) {
    const v4l2_fract f =
        interval.type == V4L2_FRMIVAL_TYPE_DISCRETE ? interval.discrete : interval.stepwise.min;
    if (f.denominator == 0) continue;
    if (!best || std::uint64_t(f.numerator) * best->denominator <
                     std::uint64_t(best->numerator) * f.denominator)
      best = f;
    if (interval.type != V4L2_FRMIVAL_TYPE_DISCRETE) break;
  }
  return best;
}

}  // namespace gridscan::drivers::v4l2
