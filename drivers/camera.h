// Camera: what every camera backend is (Aravis GigE/USB3 Vision, V4L2, the simulation). It is
// small on purpose: configure while stopped, start, trigger, grab with a timeout, stop. The state
// rules are checked here, once, before a backend's do*() is called, as libcamera's Camera checks
// before it calls its pipeline handler.
//
// Ownership: whoever makes a camera owns it (std::unique_ptr from the factory); it owns its device
// handle and buffers and releases them in its destructor, stopping first if started. A Camera is
// driven from one thread at a time (the acquisition thread); it is not safe to call concurrently.
// Errors are gridscan::Error whose message starts with id(), then says what went wrong.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "drivers/camera_config.h"
#include "drivers/frame.h"
#include "pipeline/core/error.h"

namespace gridscan::drivers {

struct SensorSize {
  int width = 0;
  int height = 0;
};

// What a camera has counted since it was opened. Nothing a device lost is hidden: a frame that
// arrived broken is counted and withheld (grab() throws FrameIncomplete), and frames the device
// numbered but never delivered are counted as lost.
struct CameraStats {
  std::uint64_t frames = 0;      // delivered by grab()
  std::uint64_t incomplete = 0;  // arrived broken (missing packets, timed out while arriving)
  std::uint64_t lost = 0;        // gaps in the device's frame numbering
  // The transport's own counters where it has them (Aravis's GigE Vision stream), else 0.
  std::uint64_t packets_missing = 0;
  std::uint64_t packets_resent = 0;

  bool operator==(const CameraStats&) const = default;
};

// grab()'s error for a frame that arrived broken: it is counted and never passed on as good. Its
// own id is not trusted (a GigE Vision frame that lost its leader packet has none), so the error
// names the frame by what the camera knows.
class FrameIncomplete : public Error {
 public:
  using Error::Error;
};

class Camera {
 public:
  virtual ~Camera() = default;
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  // The URI the camera was made from ("sim", "aravis:127.0.0.1"): names it in errors and logs.
  const std::string& id() const { return id_; }
  // The full sensor: the bound of every region of interest.
  SensorSize sensor() const { return sensor_; }
  // The configuration in force, as the device applied it (it may round exposure or gain). After
  // opening, the full sensor in Mono8 with software trigger.
  const CameraConfig& config() const { return config_; }

  // Only while stopped. Checks every field first, here (a region beyond the sensor, a non-positive
  // exposure) and against the device (a pixel format or trigger line it lacks), and throws naming
  // the field; the previous configuration then stays.
  void configure(const CameraConfig& config);

  // Starts acquisition; frames exist only between start() and stop(). start() is a no-op when
  // started. stop() drops frames not yet grabbed and is a no-op when stopped; the camera counts as
  // stopped even when the device fails to stop (the error is still thrown).
  void start();
  void stop();
  bool started() const { return started_; }

  // Software trigger mode, started: one exposure now. `pattern_index` is the pattern the caller's
  // projector shows, recorded in the frame; a backend that sees the projector itself (the
  // simulation) records what was really shown instead, so a mismatch shows up.
  void trigger(int pattern_index);

  // Started only: the next frame, waiting at most `timeout`. std::nullopt means no frame came in
  // time (a timeout is an answer, not an error: the caller decides whether to retrigger). Throws
  // when the device fails or delivers a broken frame, or one whose size or pixel format is not the
  // configuration's; the camera stays started and the next grab may succeed.
  std::optional<Frame> grab(std::chrono::milliseconds timeout);

  // The counts since the camera was opened, the transport's read now.
  CameraStats stats() const;

 protected:
  // A backend opens its device, then calls init() with what it found there.
  explicit Camera(std::string id) : id_(std::move(id)) {}
  // The sensor and the configuration the device starts with (through configure()'s checks).
  void init(SensorSize sensor, const CameraConfig& initial);
  // A backend counts what it withholds or misses here; grab() counts delivered frames itself.
  CameraStats& counts() { return stats_; }

 private:
  // The backend's part of configure(): checks `config` against the device (throwing as
  // configure() says) and applies it; returns what the device made of it.
  virtual CameraConfig doConfigure(const CameraConfig& config) = 0;
  virtual void doStart() = 0;
  virtual void doStop() = 0;
  virtual void doTrigger(int pattern_index) = 0;
  virtual std::optional<Frame> doGrab(std::chrono::milliseconds timeout) = 0;
  // Adds the transport's own counters to `stats`; called from the caller's thread.
  virtual void addTransportCounts(CameraStats& stats) const { (void)stats; }

  std::string id_;
  SensorSize sensor_;
  CameraConfig config_;
  CameraStats stats_;
  bool started_ = false;
};

}  // namespace gridscan::drivers
