// A V4L2 capture device as a Camera: URI "v4l2:<device>[?format=<fourcc>]" (device_uri.h). V4L2
// has no per-frame trigger: the device streams, software trigger mode is emulated (a trigger's
// frame is the first exposed after it, software_trigger.h), and hardware trigger mode is refused
// (docs/drivers.md, "The V4L2 backend").
#pragma once

#include <linux/videodev2.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/camera.h"
#include "drivers/camera/v4l2/device_node.h"
#include "drivers/camera/v4l2/mmap_stream.h"
#include "drivers/camera/v4l2/software_trigger.h"

namespace gridscan::drivers::v4l2 {

class V4l2Camera final : public Camera {
 public:
  // `argument` is the URI's, after "v4l2:". Throws gridscan::Error naming the URI when the device
  // does not open, is not a capture device, or offers none of the formats this backend delivers.
  explicit V4l2Camera(std::string_view argument);
  ~V4l2Camera() override;

  const std::string& path() const { return node_->path(); }
  const std::string& card() const { return card_; }
  const std::string& busInfo() const { return bus_info_; }
  // The PixelFormats the device can deliver, by name, Mono8 first.
  std::vector<std::string> deliverableFormats() const;
  // The V4L2 format and frame interval in force (the device's, read back).
  std::uint32_t fourcc() const { return fourcc_; }
  v4l2_fract frameInterval() const { return interval_; }

 private:
  // A control the camera sets: exposure or gain, and the automatic mode that overrides it.
  struct Control {
    std::uint32_t id = 0;
    std::string name;
    v4l2_queryctrl query{};
    std::uint32_t auto_id = 0;      // 0: none
    std::int32_t manual_value = 0;  // what the automatic control is set to, to switch it off
  };

  CameraConfig doConfigure(const CameraConfig& config) override;
  void doStart() override;
  void doStop() override;
  void doTrigger(int pattern_index) override;
  std::optional<Frame> doGrab(std::chrono::milliseconds timeout) override;

  std::uint32_t fourccFor(PixelFormat format) const;
  v4l2_format tryFormat(const CameraConfig& c, std::uint32_t fourcc) const;
  std::optional<std::int32_t> controlValue(const std::optional<Control>& control, double wanted,
                                           double current, double scale, const char* field,
                                           const char* unit, double uncontrolled) const;
  std::int32_t apply(const Control& control, std::int32_t value) const;
  void applyCrop(const CameraConfig& c);
  void readFormat();
  void applyInterval();
  Frame frameOf(const MmapStream::Filled& filled, int pattern_index);

  std::unique_ptr<DeviceNode> node_;
  std::string card_;
  std::string bus_info_;
  std::vector<std::uint32_t> offered_;
  std::optional<std::uint32_t> fixed_fourcc_;  // the URI's format=
  std::optional<Control> exposure_;            // V4L2_CID_EXPOSURE_ABSOLUTE, 100 us units
  std::optional<Control> gain_;                // V4L2_CID_GAIN or V4L2_CID_ANALOGUE_GAIN
  bool has_relative_exposure_ = false;         // V4L2_CID_EXPOSURE only, in the driver's units
  std::optional<v4l2_rect> crop_bounds_;       // where the device crops: the sensor
  // The format in force.
  std::uint32_t fourcc_ = 0;
  int width_ = 0;
  int height_ = 0;
  std::size_t bytes_per_line_ = 0;
  v4l2_fract interval_{};
  std::unique_ptr<MmapStream> stream_;  // exists exactly while started
  std::optional<std::uint32_t> last_sequence_;
  SoftwareTriggers triggers_;
};

}  // namespace gridscan::drivers::v4l2
