#include "sim/scaled_sensor.h"

#include <charconv>
#include <string>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::sim {

RigSpec withSensor(RigSpec rig, int width, int height) {
  const CameraIntrinsics& intrinsics = rig.camera.intrinsics;
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw Error("sensor " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside 16x16 .. 8192x8192");
  const double sx = double(width) / intrinsics.width;
  const double sy = double(height) / intrinsics.height;
  CameraIntrinsics out = intrinsics;
  out.width = width;
  out.height = height;
  out.fx *= sx;
  out.fy *= sy;
  // Pixel centres sit at integers, so the image edge is at -0.5 on both grids.
  out.cx = (intrinsics.cx + 0.5) * sx - 0.5;
  out.cy = (intrinsics.cy + 0.5) * sy - 0.5;
  rig.camera.intrinsics = out;
  return rig;
}

RigSpec withSensor(RigSpec rig, std::string_view size) {
  if (size.empty()) return rig;
  int width = 0, height = 0;
  const char* begin = size.data();
  const char* end = begin + size.size();
  auto [x, e1] = std::from_chars(begin, end, width);
  if (e1 != std::errc() || x == end || *x != 'x' || std::from_chars(x + 1, end, height).ptr != end)
    throw Error("sensor '" + std::string(size) + "' is not WIDTHxHEIGHT");
  return withSensor(std::move(rig), width, height);
}

}  // namespace gridscan::sim
