#include "tools/simcam/simcam_device.h"

#include <netinet/in.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <variant>

#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"
#include "sim/virtual_rig/udp_socket.h"
#include "tools/simcam/genicam_xml.h"

namespace gridscan::simcam {
namespace {

// GigE Vision bootstrap registers (GigE Vision 2.0, table 28): strings the discovery answer and
// the GenICam Device* features read.
constexpr guint32 kManufacturerNameAddress = 0x48;  // 32 bytes
constexpr guint32 kModelNameAddress = 0x68;         // 32 bytes
constexpr guint32 kManufacturerInfoAddress = 0xa8;  // 48 bytes
constexpr const char* kVendor = "gridscan";
constexpr const char* kModel = "simcam";
// Where gridscan-simcam.xml keeps the client's TriggerSource (0 Line0, 1 Software); the fake
// camera's own register stays at Software.
constexpr guint32 kClientTriggerSourceAddress = 0x310;
constexpr guint32 kSoftwareSource = 1;
constexpr guint32 kLine0Source = 0;
// How often the wire thread looks whether the device is being destroyed.
constexpr std::chrono::milliseconds kWirePoll{50};

void writeString(ArvFakeCamera* camera, guint32 address, std::size_t size,
                 const std::string& text) {
  std::string padded = text.substr(0, size - 1);
  padded.resize(size, '\0');
  arv_fake_camera_write_memory(camera, address, guint32(size), padded.data());
}

// The fake camera binds GVCP without telling anyone when that fails, and would then serve
// nothing; binding first ourselves turns "in use" into a clear error.
void requireGvcpPortFree(const std::string& address) {
  const std::string where = address + ":" + std::to_string(SimcamDevice::kGvcpPort) + " (GVCP)";
  const sockaddr_in at = sim::ipv4SocketAddress(address, SimcamDevice::kGvcpPort, where);
  const int fd = sim::udpSocket(where);
  const int result = bind(fd, reinterpret_cast<const sockaddr*>(&at), sizeof at);
  const int error = errno;
  close(fd);
  if (result == 0) return;
  if (error == EADDRINUSE)
    throw Error(where +
                " is in use: another GigE Vision device (a gridscan-simcam or "
                "arv-fake-gv-camera) serves this address; stop it or choose another "
                "--interface");
  if (error == EADDRNOTAVAIL) throw Error(where + ": no local interface has this address");
  throw Error(where + ": cannot bind: " + std::strerror(error));
}

void requireValidSerial(const std::string& serial) {
  bool ok = !serial.empty() && serial.size() <= 15;
  for (char c : serial)
    ok = ok && ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                c == '_' || c == '-');
  if (!ok) throw Error("serial '" + serial + "' must be 1 to 15 of A-Z a-z 0-9 _ -");
}

// The fake camera reads its GenICam description from a file; an anonymous memory file keeps the
// built-in one off the disk.
class MemoryFile {
 public:
  MemoryFile(const char* name, const char* text) : fd_(memfd_create(name, MFD_CLOEXEC)) {
    const std::size_t size = std::strlen(text);
    if (fd_ < 0 || write(fd_, text, size) != ssize_t(size))
      throw Error(std::string("cannot hold the GenICam description in memory: ") +
                  std::strerror(errno));
  }
  ~MemoryFile() {
    if (fd_ >= 0) close(fd_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

std::optional<PixelFormat> pixelFormat(ArvPixelFormat format) {
  switch (format) {
    case ARV_PIXEL_FORMAT_MONO_8:
      return PixelFormat::Mono8;
    case ARV_PIXEL_FORMAT_MONO_12:
      return PixelFormat::Mono12;
    case ARV_PIXEL_FORMAT_MONO_16:
      return PixelFormat::Mono16;
    default:
      return std::nullopt;
  }
}

// Aravis 0.8.26 (Debian 12) has the property; a build against an Aravis without it says so rather
// than serve a loss-free stream under a lossy name.
void setLostRatio(ArvGvFakeCamera* device, double ratio) {
  if (!g_object_class_find_property(G_OBJECT_GET_CLASS(device), "gvsp-lost-ratio")) {
    if (ratio == 0) return;
    throw Error("this Aravis's fake camera has no gvsp-lost-ratio property (Aravis " +
                std::to_string(arv_get_major_version()) + "." +
                std::to_string(arv_get_minor_version()) + "." +
                std::to_string(arv_get_micro_version()) + ")");
  }
  g_object_set(device, "gvsp-lost-ratio", ratio, nullptr);
}

}  // namespace

SimcamDevice::SimcamDevice(const DeviceOptions& options, const sim::VirtualRig& rig)
    : options_(options), rig_(rig) {
  requireValidSerial(options_.serial);
  requireGvcpPortFree(options_.address);
  if (!(options_.trigger_rate_hz >= 1 && options_.trigger_rate_hz <= 100000))
    throw Error("trigger rate " + std::to_string(options_.trigger_rate_hz) +
                " Hz is outside 1 .. 100000 Hz");
  if (!(options_.gvsp_lost_ratio >= 0 && options_.gvsp_lost_ratio <= 1))
    throw Error("GVSP lost ratio " + formatNumber(options_.gvsp_lost_ratio) + " is outside 0 .. 1");

  const MemoryFile xml("gridscan-simcam.xml", kGenicamXml);
  device_.reset(arv_gv_fake_camera_new_full(options_.address.c_str(), options_.serial.c_str(),
                                            xml.path().c_str()));
  if (!device_ || !arv_gv_fake_camera_is_running(device_.get()))
    throw Error("the Aravis fake camera did not start on " + options_.address);
  setLostRatio(device_.get(), options_.gvsp_lost_ratio);
  ArvFakeCamera* camera = arv_gv_fake_camera_get_fake_camera(device_.get());
  std::size_t xml_size = 0;
  arv_fake_camera_get_genicam_xml(camera, &xml_size);
  if (xml_size == 0) throw Error("the Aravis fake camera did not load the GenICam description");

  writeString(camera, kManufacturerNameAddress, 32, kVendor);
  writeString(camera, kModelNameAddress, 32, kModel);
  writeString(camera, kManufacturerInfoAddress, 48, "simulated rig camera");
  const auto width = guint32(rig_.imager().width()), height = guint32(rig_.imager().height());
  arv_fake_camera_write_register(camera, ARV_FAKE_CAMERA_REGISTER_SENSOR_WIDTH, width);
  arv_fake_camera_write_register(camera, ARV_FAKE_CAMERA_REGISTER_SENSOR_HEIGHT, height);
  arv_fake_camera_write_register(camera, ARV_FAKE_CAMERA_REGISTER_WIDTH, width);
  arv_fake_camera_write_register(camera, ARV_FAKE_CAMERA_REGISTER_HEIGHT, height);
  arv_fake_camera_set_trigger_frequency(camera, options_.trigger_rate_hz);
  arv_fake_camera_write_register(camera, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOURCE, kSoftwareSource);
  arv_fake_camera_write_register(camera, kClientTriggerSourceAddress, kSoftwareSource);
  arv_fake_camera_set_fill_pattern(camera, &SimcamDevice::fillPattern, this);
  wire_ = std::thread(&SimcamDevice::followWire, this);
}

SimcamDevice::~SimcamDevice() {
  stopping_ = true;
  wire_.join();
  // Finalizing joins the fake camera's thread, so no callback runs on a dead object.
  device_.reset();
}

bool SimcamDevice::wiredTrigger() const {
  ArvFakeCamera* camera = arv_gv_fake_camera_get_fake_camera(device_.get());
  guint32 mode = 0, source = 0;
  arv_fake_camera_read_register(camera, ARV_FAKE_CAMERA_REGISTER_TRIGGER_MODE, &mode);
  arv_fake_camera_read_register(camera, kClientTriggerSourceAddress, &source);
  return mode == 1 && source == kLine0Source;
}

void SimcamDevice::followWire() {
  ArvFakeCamera* camera = arv_gv_fake_camera_get_fake_camera(device_.get());
  std::uint64_t last = rig_.lastPulse();
  while (!stopping_) {
    const auto pulse = rig_.waitForPulse(last, std::chrono::steady_clock::now() + kWirePoll);
    if (!pulse) continue;
    last = pulse->number;
    // The fake camera takes a trigger only when it next looks; one written before it took the
    // last would merge with it. A wired camera takes every pulse, so the wire waits.
    guint32 pending = 1;
    while (!stopping_ && wiredTrigger() && arv_fake_camera_get_acquisition_status(camera) != 0 &&
           arv_fake_camera_read_register(camera, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE,
                                         &pending) &&
           pending != 0)
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    std::lock_guard lock(wire_mutex_);
    // A camera not listening on Line0, or not acquiring, ignores the line; a pulse from before the
    // last flushWire() belongs to a sequence no one waits for.
    if (!wiredTrigger() || arv_fake_camera_get_acquisition_status(camera) == 0 ||
        pulse->number <= flushed_up_to_)
      continue;
    wired_.push_back(*pulse);
    arv_fake_camera_write_register(camera, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE, 1);
  }
}

void SimcamDevice::flushWire() {
  std::lock_guard lock(wire_mutex_);
  flushed_up_to_ = rig_.lastPulse();
  wired_.clear();
  arv_fake_camera_write_register(arv_gv_fake_camera_get_fake_camera(device_.get()),
                                 ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE, 0);
}

std::string SimcamDevice::deviceId() const {
  return std::string(kVendor) + "-" + kModel + "-" + options_.serial;
}

void SimcamDevice::fillPattern(ArvBuffer* buffer, void* self, guint32 exposure_us, guint32 gain,
                               ArvPixelFormat pixel_format) {
  static_cast<SimcamDevice*>(self)->fill(buffer, exposure_us, gain, pixel_format);
}

void SimcamDevice::fill(ArvBuffer* buffer, guint32 exposure_us, guint32 gain,
                        ArvPixelFormat pixel_format) {
  const std::optional<PixelFormat> format = pixelFormat(pixel_format);
  sim::VirtualRig::Showing showing;
  std::optional<sim::VirtualRig::Pulse> pulse;
  if (wiredTrigger()) {
    std::lock_guard lock(wire_mutex_);
    if (!wired_.empty()) {
      pulse = std::move(wired_.front());
      wired_.pop_front();
    }
  }
  if (pulse) {
    showing = pulse->showing;
    // The fake camera stamps CLOCK_REALTIME at fill; this frame's exposure began at the pulse.
    const auto age = std::chrono::steady_clock::now() - pulse->time;
    arv_buffer_set_timestamp(
        buffer, guint64(std::chrono::duration_cast<std::chrono::nanoseconds>(
                            (std::chrono::system_clock::now() - age).time_since_epoch())
                            .count()));
  } else {
    showing = rig_.showing();
  }
  sim::Shot shot;
  shot.sequence = showing.sequence;
  shot.pattern = showing.pattern;
  shot.view = showing.view;
  shot.noise_seed = arv_buffer_get_frame_id(buffer);
  shot.exposure_us = exposure_us;
  shot.gain_db = gain;
  shot.pixel_format = format.value_or(PixelFormat::Mono8);
  shot.offset_x = arv_buffer_get_image_x(buffer);
  shot.offset_y = arv_buffer_get_image_y(buffer);
  shot.width = arv_buffer_get_image_width(buffer);
  shot.height = arv_buffer_get_image_height(buffer);

  // The fake camera sized the buffer for the registers' width, height and pixel format before
  // calling, and leaves received_size alone, so the data pointer is the only way in.
  auto* out = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
  const std::size_t bytes = std::size_t(std::max(0, shot.width)) *
                            std::size_t(std::max(0, shot.height)) *
                            std::size_t(bytesPerPixel(shot.pixel_format));
  try {
    if (!format)
      throw Error("pixel format " + std::to_string(unsigned(pixel_format)) + " is not served");
    const FrameImage image = rig_.imager().render(shot);
    std::visit([&](const auto& grid) { std::memcpy(out, grid.data(), grid.bytes()); }, image);
    ++frames_served_;
  } catch (const Error& e) {
    // A callback of C code cannot throw; the client gets a black frame and the log says why.
    std::memset(out, 0, bytes);
    std::fprintf(stderr, "gridscan-simcam: frame %llu: %s\n",
                 static_cast<unsigned long long>(shot.noise_seed), e.what());
  }
}

}  // namespace gridscan::simcam
