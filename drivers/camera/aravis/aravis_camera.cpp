// The Aravis backend: GigE Vision and USB3 Vision cameras through Aravis 0.8, gridscan-simcam
// included. URI "aravis:<device-id>[?<options>]", the device as Aravis names it: an IP address
// ("127.0.0.1") or "<vendor>-<model>-<serial>" as arv-tool lists them; empty for the first device
// found. The options are aravis_options.h's.
//
// Threads: Aravis objects are not thread-safe. Aravis runs two threads of its own for us: the
// stream thread, which only pops the buffers we pushed, fills them and pushes them back (we give it
// no stream callback, so none of our code runs there), and the GigE Vision heartbeat thread, whose
// "control-lost" signal only sets an atomic flag. Every other Aravis call is on the caller's
// thread.
#include <arv.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdio>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "drivers/backend_registration.h"
#include "drivers/camera/aravis/aravis_options.h"
#include "drivers/camera/aravis/frame_numbering.h"
#include "drivers/camera/aravis/glib_handles.h"
#include "pipeline/core/error.h"

namespace gridscan::drivers {
namespace {

// GigE Vision and USB3 Vision carry 16-bit pixels little-endian; frames are copied as they come.
static_assert(std::endian::native == std::endian::little,
              "the Aravis backend assumes a little-endian host");

// Frames in flight between the device and grab(): enough to absorb a slow grab, few enough that
// a stopped consumer shows up as an underrun rather than a long silent queue.
constexpr int kStreamBuffers = 8;
// How often a waiting grab looks at the control-lost flag.
constexpr std::chrono::milliseconds kControlLostPoll(50);

std::string statusName(ArvBufferStatus status) {
  switch (status) {
    case ARV_BUFFER_STATUS_SUCCESS:
      return "complete";
    case ARV_BUFFER_STATUS_CLEARED:
      return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT:
      return "timed out while arriving";
    case ARV_BUFFER_STATUS_MISSING_PACKETS:
      return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID:
      return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH:
      return "larger than its buffer";
    case ARV_BUFFER_STATUS_FILLING:
      return "still filling";
    case ARV_BUFFER_STATUS_ABORTED:
      return "aborted";
    default:
      return "status " + std::to_string(int(status));
  }
}

// Aravis's dup_available_* lists are one g_malloc'd array of borrowed strings.
std::vector<std::string> takeStrings(const char** list, guint n) {
  GMemoryPtr<const char*> owner(list);
  std::vector<std::string> out;
  for (guint i = 0; list && i < n; ++i) out.emplace_back(list[i]);
  return out;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out.empty() ? "none" : out;
}

std::string hex32(unsigned value) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", value);
  return text;
}

bool isLoopback(GSocketAddress* address) {
  return G_IS_INET_SOCKET_ADDRESS(address) &&
         g_inet_address_get_is_loopback(
             g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(address)));
}

// A packet socket sees one interface's traffic. Opened by name, a device on loopback (such as
// gridscan-simcam) may answer discovery through another interface too; Aravis then streams to that
// interface's address, but the packets travel over lo, where such a socket never looks.
bool loopbackDeviceFoundElsewhere(ArvCamera* camera) {
  if (!arv_camera_is_gv_device(camera)) return false;
  ArvGvDevice* device = ARV_GV_DEVICE(arv_camera_get_device(camera));
  return isLoopback(arv_gv_device_get_device_address(device)) &&
         !isLoopback(arv_gv_device_get_interface_address(device));
}

std::string_view activationName(TriggerEdge edge) {
  return edge == TriggerEdge::Rising ? "RisingEdge" : "FallingEdge";
}

class AravisCamera final : public Camera {
 public:
  AravisCamera(std::string_view argument, const aravis::AravisOptions& options);
  ~AravisCamera() override;

 private:
  CameraConfig doConfigure(const CameraConfig& config) override;
  void doStart() override;
  void doStop() override;
  void doTrigger(int pattern_index) override;
  std::optional<Frame> doGrab(std::chrono::milliseconds timeout) override;
  void addTransportCounts(CameraStats& stats) const override;

  void applyTransportOptions(const aravis::AravisOptions& options);
  void configureStream(ArvStream* stream) const;
  void throwIfControlLost() const;
  void checkRegion(const CameraConfig& c);
  std::vector<std::string> offeredFormats();
  std::vector<std::string> offeredEntries(const char* feature, const std::string& doing);
  void checkPixelFormat(const CameraConfig& c);
  void checkExposureAndGain(const CameraConfig& c);
  void checkTrigger(const CameraConfig& c);
  CameraConfig apply(const CameraConfig& c);
  std::uint64_t countGap(std::uint64_t frame_id);
  Frame copyFrame(ArvBuffer* buffer, int pattern_index);

  static void onControlLost(ArvDevice* device, gpointer self);

  aravis::AravisOptions options_;
  // Set from Aravis's heartbeat thread; declared before camera_ so it outlives the device.
  std::atomic<bool> control_lost_{false};
  GObjectPtr<ArvCamera> camera_;
  gulong control_lost_handler_ = 0;
  GObjectPtr<ArvStream> stream_;  // exists exactly while started
  bool has_gain_ = false;
  // Patterns of the software triggers whose frames grab() has not returned yet, oldest first.
  std::deque<int> pending_patterns_;
  // The transport's counts of streams already stopped (each stream counts from 0).
  std::uint64_t packets_missing_before_ = 0;
  std::uint64_t packets_resent_before_ = 0;
  // Since start(): the last delivered frame's id, and the broken frames since.
  std::optional<std::uint64_t> last_frame_id_;
  std::uint64_t incomplete_since_delivered_ = 0;
};

AravisCamera::AravisCamera(std::string_view argument, const aravis::AravisOptions& options)
    : Camera("aravis:" + std::string(argument)), options_(options) {
  GErrorSink err;
  const std::string& device_id = options_.device_id;
  camera_.reset(arv_camera_new(device_id.empty() ? nullptr : device_id.c_str(), err.out()));
  err.check(id(), "cannot open the device");
  if (!camera_) throw Error(id() + ": cannot open the device: no device answered");
  if (loopbackDeviceFoundElsewhere(camera_.get()))
    arv_camera_gv_set_stream_options(camera_.get(), ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
  applyTransportOptions(options_);

  SensorSize sensor;
  arv_camera_get_sensor_size(camera_.get(), &sensor.width, &sensor.height, err.out());
  err.check(id(), "reading the sensor size");
  const bool has_exposure = arv_camera_is_exposure_time_available(camera_.get(), err.out());
  err.check(id(), "looking for the exposure time feature");
  if (!has_exposure) throw Error(id() + ": the device has no exposure time feature");
  has_gain_ = arv_camera_is_gain_available(camera_.get(), err.out());
  err.check(id(), "looking for the gain feature");

  CameraConfig initial;
  initial.width = sensor.width;
  initial.height = sensor.height;
  initial.exposure_us = arv_camera_get_exposure_time(camera_.get(), err.out());
  err.check(id(), "reading the exposure time");
  if (has_gain_) {
    initial.gain = arv_camera_get_gain(camera_.get(), err.out());
    err.check(id(), "reading the gain");
  }
  init(sensor, initial);
  control_lost_handler_ = g_signal_connect(arv_camera_get_device(camera_.get()), "control-lost",
                                           G_CALLBACK(&AravisCamera::onControlLost), this);
}

AravisCamera::~AravisCamera() {
  g_signal_handler_disconnect(arv_camera_get_device(camera_.get()), control_lost_handler_);
  // A destructor cannot report; the device may be gone, and Aravis frees everything regardless.
  // A camera that stopped answering is not asked (each unanswered command takes seconds).
  if (stream_ && !control_lost_) arv_camera_stop_acquisition(camera_.get(), nullptr);
}

// On Aravis's heartbeat thread: nothing but the flag (see the threads note at the top).
void AravisCamera::onControlLost(ArvDevice*, gpointer self) {
  static_cast<AravisCamera*>(self)->control_lost_ = true;
}

void AravisCamera::throwIfControlLost() const {
  if (control_lost_) throw Error(id() + ": control lost: the camera stopped answering");
}

void AravisCamera::applyTransportOptions(const aravis::AravisOptions& o) {
  const bool gige = arv_camera_is_gv_device(camera_.get());
  if (!gige && (o.packet_size || o.socket_buffer_bytes || !o.packet_resend))
    throw Error(id() +
                ": packet-size, socket-buffer and packet-resend apply to GigE Vision "
                "devices only");
  if (!o.packet_size) return;
  GErrorSink err;
  if (*o.packet_size == aravis::AravisOptions::kAutoPacketSize) {
    arv_camera_gv_auto_packet_size(camera_.get(), err.out());
    err.check(id(), "finding the packet size (packet-size=auto)");
    return;
  }
  // A size the caller chose is kept: no adjustment when the stream is created.
  arv_camera_gv_set_packet_size_adjustment(camera_.get(), ARV_GV_PACKET_SIZE_ADJUSTMENT_NEVER);
  arv_camera_gv_set_packet_size(camera_.get(), *o.packet_size, err.out());
  err.check(id(), "setting packet-size=" + std::to_string(*o.packet_size));
  const guint applied = arv_camera_gv_get_packet_size(camera_.get(), err.out());
  err.check(id(), "reading back the packet size");
  if (int(applied) != *o.packet_size)
    throw Error(id() + ": option packet-size: the device took " + std::to_string(applied) +
                " bytes, not " + std::to_string(*o.packet_size));
}

// The region fits the sensor (Camera::configure checked); the device may still restrict it.
void AravisCamera::checkRegion(const CameraConfig& c) {
  GErrorSink err;
  const bool has_offset = arv_camera_is_region_offset_available(camera_.get(), err.out());
  err.check(id(), "looking for the region offset feature");
  if (!has_offset && (c.offset_x != 0 || c.offset_y != 0))
    throw Error(id() + ": region " + regionText(c) + ": the device cannot offset its region");
  struct Step {
    const char* name;
    int value;
    gint (*increment)(ArvCamera*, GError**);
  };
  std::vector<Step> steps{{"width", c.width, arv_camera_get_width_increment},
                          {"height", c.height, arv_camera_get_height_increment}};
  if (has_offset) {
    steps.push_back({"offset x", c.offset_x, arv_camera_get_x_offset_increment});
    steps.push_back({"offset y", c.offset_y, arv_camera_get_y_offset_increment});
  }
  for (const Step& s : steps) {
    const gint increment = s.increment(camera_.get(), err.out());
    err.check(id(), std::string("reading the ") + s.name + " increment");
    if (increment > 1 && s.value % increment != 0)
      throw Error(id() + ": " + s.name + " " + std::to_string(s.value) +
                  " is not a multiple of the device's increment " + std::to_string(increment));
  }
}

std::vector<std::string> AravisCamera::offeredFormats() {
  GErrorSink err;
  guint n = 0;
  const char** list =
      arv_camera_dup_available_pixel_formats_as_strings(camera_.get(), &n, err.out());
  std::vector<std::string> offered = takeStrings(list, n);
  err.check(id(), "listing pixel formats");
  return offered;
}

void AravisCamera::checkPixelFormat(const CameraConfig& c) {
  const std::vector<std::string> offered = offeredFormats();
  const std::string wanted(pixelFormatName(c.pixel_format));
  if (std::find(offered.begin(), offered.end(), wanted) == offered.end())
    throw Error(id() + ": pixel format " + wanted + " is not offered by the device (it offers " +
                joined(offered) + ")");
}

void AravisCamera::checkExposureAndGain(const CameraConfig& c) {
  GErrorSink err;
  double lo = 0, hi = 0;
  arv_camera_get_exposure_time_bounds(camera_.get(), &lo, &hi, err.out());
  err.check(id(), "reading the exposure time bounds");
  if (!(c.exposure_us >= lo && c.exposure_us <= hi))
    throw Error(id() + ": exposure " + std::to_string(c.exposure_us) +
                " us is outside the device's " + std::to_string(lo) + " .. " + std::to_string(hi) +
                " us");
  if (!has_gain_) {
    if (c.gain != 0) throw Error(id() + ": the device has no gain feature; gain must be 0");
    return;
  }
  arv_camera_get_gain_bounds(camera_.get(), &lo, &hi, err.out());
  err.check(id(), "reading the gain bounds");
  if (!(c.gain >= lo && c.gain <= hi))
    throw Error(id() + ": gain " + std::to_string(c.gain) + " is outside the device's " +
                std::to_string(lo) + " .. " + std::to_string(hi));
}

std::vector<std::string> AravisCamera::offeredEntries(const char* feature,
                                                      const std::string& doing) {
  GErrorSink err;
  guint n = 0;
  const char** list =
      arv_camera_dup_available_enumerations_as_strings(camera_.get(), feature, &n, err.out());
  std::vector<std::string> offered = takeStrings(list, n);
  err.check(id(), doing);
  return offered;
}

void AravisCamera::checkTrigger(const CameraConfig& c) {
  GErrorSink err;
  if (c.trigger_mode == TriggerMode::Software) {
    const bool supported = arv_camera_is_software_trigger_supported(camera_.get(), err.out());
    err.check(id(), "looking for the software trigger");
    if (!supported) throw Error(id() + ": the device has no software trigger");
  } else if (c.trigger_mode == TriggerMode::Hardware) {
    const std::string trigger = "trigger line '" + c.trigger_line + "' on the " +
                                std::string(triggerEdgeName(c.trigger_edge)) + " edge";
    const std::vector<std::string> sources =
        offeredEntries("TriggerSource", "listing trigger sources");
    if (std::find(sources.begin(), sources.end(), c.trigger_line) == sources.end())
      throw Error(id() + ": " + trigger + ": the device has no line '" + c.trigger_line +
                  "' (its trigger sources are " + joined(sources) + ")");
    const bool has_activation =
        arv_camera_is_feature_available(camera_.get(), "TriggerActivation", err.out());
    err.check(id(), "looking for the TriggerActivation feature");
    // Without the feature the device fires on an edge of its own choosing: not one we can promise.
    if (!has_activation)
      throw Error(id() + ": " + trigger +
                  ": the device has no TriggerActivation feature to choose the edge");
    const std::vector<std::string> edges =
        offeredEntries("TriggerActivation", "listing trigger activations");
    const std::string wanted(activationName(c.trigger_edge));
    if (std::find(edges.begin(), edges.end(), wanted) == edges.end())
      throw Error(id() + ": " + trigger + ": the device does not offer " + wanted +
                  " (its trigger activations are " + joined(edges) + ")");
  }
}

CameraConfig AravisCamera::doConfigure(const CameraConfig& config) {
  checkRegion(config);
  checkPixelFormat(config);
  checkExposureAndGain(config);
  checkTrigger(config);
  return apply(config);
}

CameraConfig AravisCamera::apply(const CameraConfig& c) {
  ArvCamera* cam = camera_.get();
  GErrorSink err;
  arv_camera_set_region(cam, c.offset_x, c.offset_y, c.width, c.height, err.out());
  err.check(id(), "setting region " + regionText(c));
  arv_camera_set_pixel_format_from_string(cam, std::string(pixelFormatName(c.pixel_format)).c_str(),
                                          err.out());
  err.check(id(), "setting the pixel format");
  arv_camera_set_exposure_time(cam, c.exposure_us, err.out());
  err.check(id(), "setting the exposure time");
  if (has_gain_) {
    arv_camera_set_gain(cam, c.gain, err.out());
    err.check(id(), "setting the gain");
  }
  switch (c.trigger_mode) {
    case TriggerMode::Software:
      arv_camera_set_trigger(cam, "Software", err.out());
      break;
    case TriggerMode::Hardware:
      // arv_camera_set_trigger selects FrameStart and sets RisingEdge where offered; the edge
      // asked for is set after it, on the same trigger.
      arv_camera_set_trigger(cam, c.trigger_line.c_str(), err.out());
      if (!err.failed())
        arv_camera_set_string(cam, "TriggerActivation",
                              std::string(activationName(c.trigger_edge)).c_str(), err.out());
      break;
    case TriggerMode::FreeRun:
      arv_camera_clear_triggers(cam, err.out());
      break;
  }
  err.check(id(), "setting " + std::string(triggerModeName(c.trigger_mode)) + " trigger");
  arv_camera_set_acquisition_mode(cam, ARV_ACQUISITION_MODE_CONTINUOUS, err.out());
  err.check(id(), "setting continuous acquisition");

  // What the device made of it: it may round the region, exposure or gain to its own steps.
  CameraConfig applied = c;
  arv_camera_get_region(cam, &applied.offset_x, &applied.offset_y, &applied.width, &applied.height,
                        err.out());
  err.check(id(), "reading back the region");
  applied.exposure_us = arv_camera_get_exposure_time(cam, err.out());
  err.check(id(), "reading back the exposure time");
  if (has_gain_) {
    applied.gain = arv_camera_get_gain(cam, err.out());
    err.check(id(), "reading back the gain");
  }
  return applied;
}

// Before acquisition starts, so the stream thread, idle until the first packet, reads the
// settings only after they are made.
void AravisCamera::configureStream(ArvStream* stream) const {
  if (!ARV_IS_GV_STREAM(stream)) return;
  if (options_.socket_buffer_bytes)
    g_object_set(stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                 *options_.socket_buffer_bytes, nullptr);
  g_object_set(stream, "packet-resend",
               options_.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS
                                      : ARV_GV_STREAM_PACKET_RESEND_NEVER,
               nullptr);
}

void AravisCamera::doStart() {
  throwIfControlLost();
  GErrorSink err;
  // No stream callback (the threads note at the top): the stream thread only fills buffers.
  GObjectPtr<ArvStream> stream(
      arv_camera_create_stream(camera_.get(), nullptr, nullptr, err.out()));
  err.check(id(), "creating the stream");
  if (!stream) throw Error(id() + ": creating the stream failed");
  configureStream(stream.get());
  const guint payload = arv_camera_get_payload(camera_.get(), err.out());
  err.check(id(), "reading the payload size");
  for (int i = 0; i < kStreamBuffers; ++i)
    arv_stream_push_buffer(stream.get(), arv_buffer_new_allocate(payload));
  arv_camera_start_acquisition(camera_.get(), err.out());
  err.check(id(), "starting acquisition");
  pending_patterns_.clear();
  last_frame_id_.reset();
  incomplete_since_delivered_ = 0;
  stream_ = std::move(stream);
}

void AravisCamera::doStop() {
  GErrorSink err;
  if (!control_lost_) arv_camera_stop_acquisition(camera_.get(), err.out());
  CameraStats transport;
  addTransportCounts(transport);
  packets_missing_before_ = transport.packets_missing;
  packets_resent_before_ = transport.packets_resent;
  stream_.reset();  // joins the stream thread and frees its buffers
  pending_patterns_.clear();
  err.check(id(), "stopping acquisition");
}

void AravisCamera::addTransportCounts(CameraStats& stats) const {
  stats.packets_missing += packets_missing_before_;
  stats.packets_resent += packets_resent_before_;
  if (!stream_ || !ARV_IS_GV_STREAM(stream_.get())) return;
  guint64 resent = 0, missing = 0;
  arv_gv_stream_get_statistics(ARV_GV_STREAM(stream_.get()), &resent, &missing);
  stats.packets_missing += missing;
  stats.packets_resent += resent;
}

void AravisCamera::doTrigger(int pattern_index) {
  throwIfControlLost();
  GErrorSink err;
  arv_camera_software_trigger(camera_.get(), err.out());
  err.check(id(), "software trigger");
  pending_patterns_.push_back(pattern_index);
}

std::optional<Frame> AravisCamera::doGrab(std::chrono::milliseconds timeout) {
  // In slices, so that a camera that stops answering is reported within the timeout.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  ArvBuffer* buffer = nullptr;
  for (;;) {
    throwIfControlLost();
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(
        deadline - std::chrono::steady_clock::now());
    const auto slice = std::clamp<std::chrono::microseconds>(left, {}, kControlLostPoll);
    buffer = arv_stream_timeout_pop_buffer(stream_.get(), guint64(slice.count()));
    if (buffer) break;
    if (left <= kControlLostPoll) return std::nullopt;
  }
  // Back to the stream whatever happens below, so the device never runs out of buffers.
  struct Requeue {
    ArvStream* stream;
    ArvBuffer* buffer;
    ~Requeue() { arv_stream_push_buffer(stream, buffer); }
  } requeue{stream_.get(), buffer};

  // A broken frame still answered its trigger, so it takes that trigger's pattern with it.
  int pattern_index = Frame::kUnknownPattern;
  if (config().trigger_mode == TriggerMode::Software && !pending_patterns_.empty()) {
    pattern_index = pending_patterns_.front();
    pending_patterns_.pop_front();
  }
  return copyFrame(buffer, pattern_index);
}

// Only a complete frame's id is trusted: Aravis takes a buffer's id from the frame's leader
// packet, so a frame that lost its leader carries the id of the buffer's previous frame. Between
// two complete frames, the ids in between are the broken frames and the lost ones. Returns the
// lost ones.
std::uint64_t AravisCamera::countGap(std::uint64_t frame_id) {
  std::uint64_t lost = 0;
  if (last_frame_id_) {
    const std::uint64_t missed = aravis::framesMissedBetween(*last_frame_id_, frame_id);
    lost = missed - std::min(missed, incomplete_since_delivered_);
    counts().lost += lost;
  }
  last_frame_id_ = frame_id;
  incomplete_since_delivered_ = 0;
  return lost;
}

Frame AravisCamera::copyFrame(ArvBuffer* buffer, int pattern_index) {
  const ArvBufferStatus status = arv_buffer_get_status(buffer);
  if (status != ARV_BUFFER_STATUS_SUCCESS) {
    ++counts().incomplete;
    ++incomplete_since_delivered_;
    // Its own id may be stale (countGap), so it is named by the last good one.
    throw FrameIncomplete(id() + ": a frame " +
                          (last_frame_id_ ? "after frame " + std::to_string(*last_frame_id_)
                                          : std::string("before the first complete one")) +
                          " is incomplete: " + statusName(status));
  }
  const std::uint64_t frame_id = arv_buffer_get_frame_id(buffer);
  const std::string which = id() + ": frame " + std::to_string(frame_id);
  if (arv_buffer_get_payload_type(buffer) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE)
    throw Error(which + " is not an image (payload type " +
                std::to_string(int(arv_buffer_get_payload_type(buffer))) + ")");

  Frame frame;
  frame.id = frame_id;
  frame.device_timestamp_ns = std::int64_t(arv_buffer_get_timestamp(buffer));
  frame.host_timestamp_ns = std::int64_t(arv_buffer_get_system_timestamp(buffer));
  frame.pattern_index = pattern_index;
  const ArvPixelFormat format = arv_buffer_get_image_pixel_format(buffer);
  switch (format) {
    case ARV_PIXEL_FORMAT_MONO_8:
      frame.pixel_format = PixelFormat::Mono8;
      break;
    case ARV_PIXEL_FORMAT_MONO_12:
      frame.pixel_format = PixelFormat::Mono12;
      break;
    case ARV_PIXEL_FORMAT_MONO_16:
      frame.pixel_format = PixelFormat::Mono16;
      break;
    default:
      throw Error(which + " has pixel format " + hex32(format) + ", not Mono8, Mono12 or Mono16");
  }

  const int width = arv_buffer_get_image_width(buffer);
  const int height = arv_buffer_get_image_height(buffer);
  gint x_padding = 0, y_padding = 0;
  arv_buffer_get_image_padding(buffer, &x_padding, &y_padding);
  const std::size_t row_bytes = std::size_t(width) * std::size_t(bytesPerPixel(frame.pixel_format));
  const std::size_t stride = row_bytes + std::size_t(std::max(0, x_padding));
  std::size_t size = 0;
  const auto* data = static_cast<const std::uint8_t*>(arv_buffer_get_image_data(buffer, &size));
  if (width <= 0 || height <= 0 || !data || size < stride * std::size_t(height - 1) + row_bytes)
    throw Error(which + " holds " + std::to_string(size) + " bytes, too few for " +
                std::to_string(width) + "x" + std::to_string(height) + " " +
                std::string(pixelFormatName(frame.pixel_format)));

  auto copy = [&](auto image) {
    for (int v = 0; v < height; ++v)
      std::memcpy(image.row(v), data + stride * std::size_t(v), row_bytes);
    frame.image = std::move(image);
  };
  if (frame.pixel_format == PixelFormat::Mono8)
    copy(Image8(width, height));
  else
    copy(Image16(width, height));
  frame.lost_before = countGap(frame_id);
  return frame;
}

std::unique_ptr<Camera> makeAravisCamera(std::string_view argument, const DeviceContext&) {
  const std::string uri = "aravis:" + std::string(argument);
  return std::make_unique<AravisCamera>(argument, aravis::parseAravisOptions(uri, argument));
}

// Reads only: opening an AravisCamera would configure the device (full sensor, Mono8, software
// trigger) and so change what another program streams from it. A GigE Vision camera is listed by
// its address, which stays valid as the URI's argument; others (USB3 Vision) by Aravis's device id.
std::vector<CameraInfo> listAravisCameras(const DeviceContext&) {
  arv_update_device_list();
  std::vector<CameraInfo> out;
  for (guint i = 0; i < arv_get_n_devices(); ++i) {
    const char* protocol = arv_get_device_protocol(i);
    const char* address = arv_get_device_address(i);
    const char* device_id = arv_get_device_id(i);
    const bool gige = protocol && std::string_view(protocol) == "GigEVision" && address;
    const std::string argument = gige ? address : (device_id ? device_id : "");
    CameraInfo info;
    info.uri = "aravis:" + argument;
    info.model = arv_get_device_model(i) ? arv_get_device_model(i) : "";
    info.serial = arv_get_device_serial_nbr(i) ? arv_get_device_serial_nbr(i) : "";

    GErrorSink err;
    GObjectPtr<ArvCamera> camera(arv_camera_new(argument.c_str(), err.out()));
    err.check(info.uri, "cannot open the device");
    if (!camera) throw Error(info.uri + ": cannot open the device: no device answered");
    arv_camera_get_sensor_size(camera.get(), &info.sensor.width, &info.sensor.height, err.out());
    err.check(info.uri, "reading the sensor size");
    guint n = 0;
    const char** list =
        arv_camera_dup_available_pixel_formats_as_strings(camera.get(), &n, err.out());
    const std::vector<std::string> offered = takeStrings(list, n);
    err.check(info.uri, "listing pixel formats");
    // Those this backend delivers.
    for (const PixelFormat p : {PixelFormat::Mono8, PixelFormat::Mono12, PixelFormat::Mono16})
      if (std::find(offered.begin(), offered.end(), pixelFormatName(p)) != offered.end())
        info.pixel_formats.emplace_back(pixelFormatName(p));
    out.push_back(std::move(info));
  }
  return out;
}

const CameraRegistration kRegistration{"aravis", makeAravisCamera, listAravisCameras};

}  // namespace

}  // namespace gridscan::drivers
