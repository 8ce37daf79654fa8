#include "drivers/camera/v4l2/v4l2_camera.h"

#include <cmath>
#include <utility>

#include "drivers/camera/v4l2/device_lookup.h"
#include "drivers/camera/v4l2/device_uri.h"
#include "drivers/camera/v4l2/formats.h"
#include "drivers/camera/v4l2/software_trigger.h"
#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"

namespace gridscan::drivers::v4l2 {
namespace {

// Enough to absorb a slow grab at the device's rate; each is a whole frame of kernel memory.
constexpr int kStreamBuffers = 4;
constexpr PixelFormat kPixelFormats[] = {PixelFormat::Mono8, PixelFormat::Mono12,
                                         PixelFormat::Mono16};
// What config() says of exposure and gain on a device without the control: CameraConfig's own
// defaults, so that a default config asks for no change.
const CameraConfig kUncontrolled{};

}  // namespace

V4l2Camera::V4l2Camera(std::string_view argument) : Camera("v4l2:" + std::string(argument)) {
  const DeviceUri uri = parseDeviceUri(argument, id());
  node_ = std::make_unique<DeviceNode>(findDevice(uri, id()), id());
  const v4l2_capability cap = node_->capability();
  card_ = DeviceNode::card(cap);
  bus_info_ = DeviceNode::busInfo(cap);
  if (!DeviceNode::canCapture(cap))
    throw Error(id() + " (" + card_ + "): not a capture device (it offers " +
                DeviceNode::capsText(DeviceNode::nodeCaps(cap)) +
                "; this backend needs video capture with streaming)");

  offered_ = node_->formats();
  std::vector<std::uint32_t> usable;
  for (const std::uint32_t f : offered_)
    if (deliveredAs(f) && (!uri.fourcc || f == *uri.fourcc)) usable.push_back(f);
  if (uri.fourcc && usable.empty())
    throw Error(id() + ": the device does not offer format " + fourccName(*uri.fourcc) +
                " (it offers " + fourccList(offered_) + ")");
  if (usable.empty())
    throw Error(id() + ": the device offers none of the formats this backend delivers (" +
                fourccList(deliverableFourccs()) + "); it offers " + fourccList(offered_));
  fixed_fourcc_ = uri.fourcc;

  if (const auto q = node_->control(V4L2_CID_EXPOSURE_ABSOLUTE))
    exposure_ = Control{V4L2_CID_EXPOSURE_ABSOLUTE, "V4L2_CID_EXPOSURE_ABSOLUTE", *q,
                        node_->control(V4L2_CID_EXPOSURE_AUTO) ? V4L2_CID_EXPOSURE_AUTO : 0u,
                        V4L2_EXPOSURE_MANUAL};
  has_relative_exposure_ = !exposure_ && node_->control(V4L2_CID_EXPOSURE);
  for (const auto& [cid, name] :
       {std::pair<std::uint32_t, const char*>{V4L2_CID_GAIN, "V4L2_CID_GAIN"},
        std::pair<std::uint32_t, const char*>{V4L2_CID_ANALOGUE_GAIN, "V4L2_CID_ANALOGUE_GAIN"}})
    if (const auto q = node_->control(cid); q && !gain_)
      gain_ = Control{cid, name, *q, node_->control(V4L2_CID_AUTOGAIN) ? V4L2_CID_AUTOGAIN : 0u, 0};

  crop_bounds_ = cropBounds(*node_);
  const SensorSize sensor = sensorSize(*node_, usable);
  CameraConfig initial;
  initial.width = sensor.width;
  initial.height = sensor.height;
  for (const PixelFormat p : kPixelFormats)
    if (fourccFor(p) != 0) {
      initial.pixel_format = p;
      break;
    }
  // A pattern sequence needs one exposure and gain throughout: the automatic modes go off, and
  // the values the device had stay.
  initial.exposure_us =
      exposure_ ? 100.0 * apply(*exposure_, node_->getControl(exposure_->id, exposure_->name))
                : kUncontrolled.exposure_us;
  initial.gain =
      gain_ ? apply(*gain_, node_->getControl(gain_->id, gain_->name)) : kUncontrolled.gain;
  init(sensor, initial);
}

V4l2Camera::~V4l2Camera() = default;

std::vector<std::string> V4l2Camera::deliverableFormats() const {
  return deliverablePixelFormats(fixed_fourcc_ ? std::vector{*fixed_fourcc_} : offered_);
}

// 0 when the device cannot deliver `format`.
std::uint32_t V4l2Camera::fourccFor(PixelFormat format) const {
  if (fixed_fourcc_) return deliveredAs(*fixed_fourcc_) == format ? *fixed_fourcc_ : 0;
  try {
    return chooseFourcc(format, offered_, id());
  } catch (const Error&) {
    return 0;
  }
}

v4l2_format V4l2Camera::tryFormat(const CameraConfig& c, std::uint32_t fourcc) const {
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  format.fmt.pix.width = std::uint32_t(c.width);
  format.fmt.pix.height = std::uint32_t(c.height);
  format.fmt.pix.pixelformat = fourcc;
  format.fmt.pix.field = V4L2_FIELD_NONE;
  node_->ioctl(VIDIOC_TRY_FMT, &format, "VIDIOC_TRY_FMT " + fourccName(fourcc));
  const v4l2_pix_format& pix = format.fmt.pix;
  if (pix.pixelformat != fourcc)
    throw Error(id() + ": the device turned format " + fourccName(fourcc) + " into " +
                fourccName(pix.pixelformat));
  if (int(pix.width) != c.width || int(pix.height) != c.height)
    throw Error(id() + ": region " + regionText(c) + ": the device has no " +
                std::to_string(c.width) + "x" + std::to_string(c.height) + " " +
                fourccName(fourcc) + " frame (nearest " + std::to_string(pix.width) + "x" +
                std::to_string(pix.height) + "; it offers " + frameSizesText(*node_, fourcc) + ")");
  if (pix.field != V4L2_FIELD_NONE)
    throw Error(id() + ": the device delivers " + fourccName(fourcc) +
                " only interlaced; this backend takes progressive frames");
  return format;
}

// The raw value to write for `wanted`, or std::nullopt when it is the value in force. Throws naming
// the control when the device lacks it or `wanted` is outside its range.
std::optional<std::int32_t> V4l2Camera::controlValue(const std::optional<Control>& control,
                                                     double wanted, double current, double scale,
                                                     const char* field, const char* unit,
                                                     double uncontrolled) const {
  if (wanted == current) return std::nullopt;
  const std::string asked =
      id() + ": " + field + " " + formatNumber(wanted) + (*unit ? " " : "") + unit;
  if (!control)
    throw Error(asked + ": the device has no " + field + " control, so " + field +
                " must stay at " + formatNumber(uncontrolled) + (*unit ? " " : "") + unit +
                ", which stands for the device's own" +
                (std::string(field) == "exposure" && has_relative_exposure_
                     ? " (it has V4L2_CID_EXPOSURE, whose unit is the driver's; this backend "
                       "sets only V4L2_CID_EXPOSURE_ABSOLUTE)"
                     : ""));
  const v4l2_queryctrl& q = control->query;
  const double raw = std::round(wanted / scale);
  if (!(raw >= q.minimum && raw <= q.maximum))
    throw Error(asked + " is outside the device's " + formatNumber(q.minimum * scale) + " .. " +
                formatNumber(q.maximum * scale) + (*unit ? " " : "") + unit + " (" + control->name +
                ")");
  const std::int32_t step = q.step > 0 ? q.step : 1;
  return q.minimum + std::int32_t(std::lround((raw - q.minimum) / step)) * step;
}

// Switches the automatic mode off, sets the control, and returns what the device then reports.
std::int32_t V4l2Camera::apply(const Control& control, std::int32_t value) const {
  if (control.auto_id)
    node_->setControl(control.auto_id, control.manual_value,
                      "the automatic mode of " + control.name);
  node_->setControl(control.id, value, control.name);
  return node_->getControl(control.id, control.name);
}

CameraConfig V4l2Camera::doConfigure(const CameraConfig& c) {
  if (c.trigger_mode == TriggerMode::Hardware)
    throw Error(id() + ": hardware trigger (line '" + c.trigger_line +
                "') is not available: V4L2 has no trigger input; use software trigger (emulated: "
                "the first frame exposed after trigger()) or free-run");
  if ((c.offset_x != 0 || c.offset_y != 0) && !crop_bounds_)
    throw Error(id() + ": region " + regionText(c) +
                ": the device does not crop (VIDIOC_G_SELECTION has no crop bounds), so the "
                "offsets must be 0");
  const std::uint32_t fourcc = fourccFor(c.pixel_format);
  if (fourcc == 0) {
    if (fixed_fourcc_)
      throw Error(id() + ": pixel format " + std::string(pixelFormatName(c.pixel_format)) +
                  ": the URI fixes format " + fourccName(*fixed_fourcc_) + ", which delivers " +
                  std::string(pixelFormatName(*deliveredAs(*fixed_fourcc_))));
    chooseFourcc(c.pixel_format, offered_, id());  // throws, naming what the device offers
  }
  v4l2_format format = tryFormat(c, fourcc);
  const std::optional<std::int32_t> exposure =
      controlValue(exposure_, c.exposure_us, config().exposure_us, 100, "exposure", "us",
                   kUncontrolled.exposure_us);
  const std::optional<std::int32_t> gain =
      controlValue(gain_, c.gain, config().gain, 1, "gain", "", kUncontrolled.gain);

  node_->ioctl(VIDIOC_S_FMT, &format, "VIDIOC_S_FMT " + fourccName(fourcc));
  if (crop_bounds_) applyCrop(c);
  readFormat();
  if (fourcc_ != fourcc || width_ != c.width || height_ != c.height)
    throw Error(id() + ": region " + regionText(c) + ": the device then delivers " +
                std::to_string(width_) + "x" + std::to_string(height_) + " " + fourccName(fourcc_) +
                " frames");
  applyInterval();

  CameraConfig applied = c;
  applied.width = width_;
  applied.height = height_;
  applied.pixel_format = *deliveredAs(fourcc_);
  if (exposure) applied.exposure_us = 100.0 * apply(*exposure_, *exposure);
  if (gain) applied.gain = apply(*gain_, *gain);
  return applied;
}

// On a device that crops, the region is the crop rectangle, and the frame (of the region's size)
// takes it 1:1.
void V4l2Camera::applyCrop(const CameraConfig& c) {
  v4l2_selection selection{};
  selection.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  selection.target = V4L2_SEL_TGT_CROP;
  selection.r = {crop_bounds_->left + c.offset_x, crop_bounds_->top + c.offset_y,
                 std::uint32_t(c.width), std::uint32_t(c.height)};
  const v4l2_rect wanted = selection.r;
  node_->ioctl(VIDIOC_S_SELECTION, &selection,
               "VIDIOC_S_SELECTION (crop to " + regionText(c) + ")");
  const v4l2_rect& r = selection.r;
  if (r.left != wanted.left || r.top != wanted.top || r.width != wanted.width ||
      r.height != wanted.height)
    throw Error(id() + ": region " + regionText(c) + ": the device cropped " +
                std::to_string(r.width) + "x" + std::to_string(r.height) + " at (" +
                std::to_string(r.left - crop_bounds_->left) + ", " +
                std::to_string(r.top - crop_bounds_->top) + ") instead");
}

// The format in force, as the device reports it.
void V4l2Camera::readFormat() {
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  node_->ioctl(VIDIOC_G_FMT, &format, "VIDIOC_G_FMT");
  fourcc_ = format.fmt.pix.pixelformat;
  width_ = int(format.fmt.pix.width);
  height_ = int(format.fmt.pix.height);
  bytes_per_line_ = std::max<std::size_t>(format.fmt.pix.bytesperline,
                                          std::size_t(width_) * bytesPerSample(fourcc_));
}

// The frame rate is the fastest the device offers for the format and size: free-running, frames
// come as fast as they can; triggered, a trigger waits least for its frame.
void V4l2Camera::applyInterval() {
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (node_->tryIoctl(VIDIOC_G_PARM, &parm) != 0) {
    interval_ = {};
    return;
  }
  const std::optional<v4l2_fract> shortest = shortestInterval(*node_, fourcc_, width_, height_);
  if (shortest && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
    parm.parm.capture.timeperframe = *shortest;
    node_->ioctl(VIDIOC_S_PARM, &parm, "VIDIOC_S_PARM (frame interval)");
  }
  interval_ = parm.parm.capture.timeperframe;
}

void V4l2Camera::doStart() {
  auto stream = std::make_unique<MmapStream>(*node_, kStreamBuffers);
  if (config().trigger_mode == TriggerMode::Software) {
    const std::uint32_t flags = stream->timestampFlags();
    if ((flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) != V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC)
      throw Error(id() +
                  ": software trigger needs buffer timestamps on CLOCK_MONOTONIC, and the "
                  "device's are not; use free-run");
    if ((flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) != V4L2_BUF_FLAG_TSTAMP_SRC_SOE &&
        interval_.denominator == 0)
      throw Error(id() +
                  ": software trigger needs the frame interval, which the device does not "
                  "report; use free-run");
  }
  stream_ = std::move(stream);
  last_sequence_.reset();
  triggers_.clear();
}

void V4l2Camera::doStop() {
  stream_.reset();
  triggers_.clear();
}

void V4l2Camera::doTrigger(int pattern_index) {
  triggers_.add(pattern_index);
}

std::optional<Frame> V4l2Camera::doGrab(std::chrono::milliseconds timeout) {
  const bool triggered = config().trigger_mode == TriggerMode::Software;
  const std::int64_t interval_ns = interval_.denominator ? std::int64_t(interval_.numerator) *
                                                               1'000'000'000 / interval_.denominator
                                                         : 0;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const std::optional<SoftwareTriggers::Trigger> trigger = triggers_.oldest();
    if (triggered && !trigger) return std::nullopt;  // no trigger, no frame
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    const std::optional<MmapStream::Filled> filled =
        stream_->dequeue(std::max(left, std::chrono::milliseconds(0)));
    if (!filled) return std::nullopt;
    // Back to the driver whatever happens below, so the device never runs out of buffers.
    struct Requeue {
      MmapStream& stream;
      const v4l2_buffer& buffer;
      ~Requeue() { stream.requeue(buffer); }
    } requeue{*stream_, filled->buffer};
    if (!triggered) return frameOf(*filled, Frame::kUnknownPattern);
    if (!exposedAfter(filled->buffer, trigger->monotonic_ns, interval_ns)) continue;  // stale
    triggers_.done();  // a broken frame answered its trigger too
    return frameOf(*filled, trigger->pattern_index);
  }
}

// Free-running, a gap in the device's numbering is frames lost; with a software trigger, frames
// between triggers are unwanted, and the driver drops them when no buffer is free.
Frame V4l2Camera::frameOf(const MmapStream::Filled& filled, int pattern_index) {
  const v4l2_buffer& b = filled.buffer;
  Frame frame;
  frame.id = b.sequence;
  frame.pattern_index = pattern_index;
  // The device's numbering, 32 bits: a frame numbered below the last one restarts the count.
  if (config().trigger_mode == TriggerMode::FreeRun && last_sequence_ &&
      b.sequence > *last_sequence_ + 1) {
    frame.lost_before = b.sequence - *last_sequence_ - 1;
    counts().lost += frame.lost_before;
  }
  last_sequence_ = b.sequence;
  const std::string which = id() + ": frame " + std::to_string(b.sequence);
  if (b.flags & V4L2_BUF_FLAG_ERROR) {
    ++counts().incomplete;
    throw FrameIncomplete(which + " is broken (the driver flagged it V4L2_BUF_FLAG_ERROR)");
  }

  frame.device_timestamp_ns = timestampNs(b);
  const std::int64_t realtime = realtimeNs();
  frame.host_timestamp_ns =
      (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC
          ? frame.device_timestamp_ns + (realtime - monotonicNs())
          : realtime;
  frame.pixel_format = *deliveredAs(fourcc_);
  frame.image = copyImage(fourcc_, filled.data, b.bytesused ? b.bytesused : b.length, width_,
                          height_, bytes_per_line_, which);
  return frame;
}

}  // namespace gridscan::drivers::v4l2
