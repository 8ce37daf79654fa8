// Frame: one image from a camera, with what is known about when and under which pattern it was
// taken.
#pragma once

#include <cstdint>
#include <variant>

#include "pipeline/core/grid.h"
#include "pipeline/core/pixel_format.h"

namespace gridscan::drivers {

struct Frame {
  static constexpr int kUnknownPattern = -1;

  // The device's frame counter. GigE Vision block ids are 16 bits and wrap (skipping 0), so ids
  // order frames only over short runs.
  std::uint64_t id = 0;
  // Frames the device numbered between the previous frame delivered and this one, which never
  // arrived (also counted in CameraStats::lost). 0 for the first frame after start().
  std::uint64_t lost_before = 0;
  // The device's clock, ns; its epoch is the device's own.
  std::int64_t device_timestamp_ns = 0;
  // Host CLOCK_REALTIME when the frame reached the host, ns since the Unix epoch (as in
  // PatchMetadata), so frames of different devices compare.
  std::int64_t host_timestamp_ns = 0;
  // The pattern the projector showed at this frame's trigger, or kUnknownPattern (free-run, or a
  // hardware trigger the camera cannot attribute; the caller then pairs frames by order).
  int pattern_index = kUnknownPattern;
  PixelFormat pixel_format = PixelFormat::Mono8;
  FrameImage image;  // Image8 for Mono8; Image16 for Mono12 (low 12 bits) and Mono16

  int width() const {
    return std::visit([](const auto& i) { return i.width(); }, image);
  }
  int height() const {
    return std::visit([](const auto& i) { return i.height(); }, image);
  }
};

}  // namespace gridscan::drivers
