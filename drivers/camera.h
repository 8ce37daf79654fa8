// Camera: the interface every camera backend implements (Aravis GigE/USB3 Vision, V4L2, the
// in-process simulation). It is small on purpose: configure while stopped, start, trigger, grab
// with a timeout, stop.
//
// Ownership: whoever makes a camera owns it (std::unique_ptr from the factory); it owns its device
// handle and buffers and releases them in its destructor, stopping first if started. A Camera is
// driven from one thread at a time (the acquisition thread); it is not safe to call concurrently.
// Errors are gridscan::Error whose message starts with id(), then says what went wrong.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "drivers/camera_config.h"
#include "drivers/frame.h"

namespace gridscan::drivers {

struct SensorSize {
  int width = 0;
  int height = 0;
};

class Camera {
 public:
  virtual ~Camera() = default;
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  // The URI the camera was made from ("sim", "aravis:127.0.0.1"): names it in errors and logs.
  virtual const std::string& id() const = 0;
  // The full sensor: the bound of every region of interest.
  virtual SensorSize sensor() const = 0;
  // The configuration in force, as the device applied it (it may round exposure or gain). After
  // opening, the full sensor in Mono8 with software trigger.
  virtual const CameraConfig& config() const = 0;

  // Only while stopped. Checks every field against the device first and throws naming the field
  // (an unknown pixel format, a region beyond the sensor); the previous configuration then stays.
  virtual void configure(const CameraConfig& config) = 0;

  // Starts acquisition; frames exist only between start() and stop(). stop() drops frames not yet
  // grabbed and is a no-op when stopped.
  virtual void start() = 0;
  virtual void stop() = 0;
  virtual bool started() const = 0;

  // Software trigger mode, started: one exposure now. `pattern_index` is the pattern the caller's
  // projector shows, recorded in the frame; a backend that sees the projector itself (the
  // simulation) records what was really shown instead, so a mismatch shows up in tests.
  virtual void trigger(int pattern_index) = 0;

  // The next frame, waiting at most `timeout`. std::nullopt means no frame came in time (a timeout
  // is an answer, not an error: the caller decides whether to retrigger). Throws when the device
  // fails or delivers a broken frame; the camera stays started and the next grab may succeed.
  virtual std::optional<Frame> grab(std::chrono::milliseconds timeout) = 0;

 protected:
  Camera() = default;
};

}  // namespace gridscan::drivers
