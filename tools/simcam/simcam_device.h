// SimcamDevice: gridscan-simcam's GigE Vision side. An Aravis ArvGvFakeCamera on one IPv4 address
// speaks GVCP and GVSP and keeps the registers (with gridscan-simcam.xml as its GenICam
// description); its fill-pattern callback renders what the VirtualRig shows, for the Width,
// Height, OffsetX/Y, PixelFormat, ExposureTime and Gain in its registers, with the frame id as
// noise seed.
//
// The fake camera fires only free-running or on TriggerSoftware, never on a line. So the simcam
// emulates a wired camera: its TriggerSource is kept in a register of its own, and while the client
// chose Line0 with TriggerMode On, a wire thread follows the rig's trigger line and, for each pulse
// that reaches it, fires the fake camera (TriggerSoftware) and hands the fill callback what that
// pulse lit and when, which becomes the frame's image and device timestamp (the exposure's start,
// as a wired camera stamps it).
#pragma once

#include <arv.h>

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "sim/virtual_rig/virtual_rig.h"

namespace gridscan::simcam {

struct DeviceOptions {
  std::string address = "127.0.0.1";  // IPv4 address of a local interface
  std::string serial = "SIM01";       // 1..15 of [A-Za-z0-9_-]
  // How often the fake camera looks for a software trigger (its default is 25 Hz); frames follow
  // triggers by up to one period.
  double trigger_rate_hz = 1000;
  // The share of GVSP packets the fake camera drops instead of sending (its "gvsp-lost-ratio"),
  // 0 .. 1: a lossy link, for testing clients. The fake camera does not answer resend requests.
  double gvsp_lost_ratio = 0;
};

class SimcamDevice {
 public:
  static constexpr int kGvcpPort = 3956;

  // `rig` is borrowed and must outlive the device. Throws gridscan::Error when the address is no
  // local interface's, its GVCP port is taken, or the serial, trigger rate or lost ratio is not
  // valid.
  SimcamDevice(const DeviceOptions& options, const sim::VirtualRig& rig);
  ~SimcamDevice();
  SimcamDevice(const SimcamDevice&) = delete;
  SimcamDevice& operator=(const SimcamDevice&) = delete;

  // How Aravis names the device: "gridscan-simcam-<serial>".
  std::string deviceId() const;
  std::uint64_t framesServed() const { return frames_served_; }
  // Forgets the pulses on the wire that no frame took yet (and a trigger the fake camera has not
  // taken): called when a sequence is loaded, so frames of an aborted run never reach the next.
  void flushWire();

 private:
  static void fillPattern(ArvBuffer* buffer, void* self, guint32 exposure_us, guint32 gain,
                          ArvPixelFormat pixel_format);
  void fill(ArvBuffer* buffer, guint32 exposure_us, guint32 gain, ArvPixelFormat pixel_format);
  bool wiredTrigger() const;  // the client chose TriggerMode On, TriggerSource Line0
  void followWire();          // the wire thread

  struct Unref {
    void operator()(ArvGvFakeCamera* device) const { g_object_unref(device); }
  };

  DeviceOptions options_;
  const sim::VirtualRig& rig_;
  std::unique_ptr<ArvGvFakeCamera, Unref> device_;
  std::atomic<std::uint64_t> frames_served_{0};
  std::mutex wire_mutex_;
  std::deque<sim::VirtualRig::Pulse> wired_;  // pulses that fired the camera, not yet filled
  std::uint64_t flushed_up_to_ = 0;           // pulses up to this number are ignored
  std::atomic<bool> stopping_{false};
  std::thread wire_;
};

}  // namespace gridscan::simcam
