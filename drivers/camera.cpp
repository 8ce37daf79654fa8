#include "drivers/camera.h"

#include <cmath>
#include <string>
#include <variant>

#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"

namespace gridscan::drivers {

void Camera::init(SensorSize sensor, const CameraConfig& initial) {
  sensor_ = sensor;
  configure(initial);
}

void Camera::configure(const CameraConfig& c) {
  if (started_) throw Error(id_ + ": configure while started (stop first)");
  if (c.width < 1 || c.height < 1 || c.offset_x < 0 || c.offset_y < 0 ||
      c.offset_x + c.width > sensor_.width || c.offset_y + c.height > sensor_.height)
    throw Error(id_ + ": region " + regionText(c) + " does not fit the " +
                std::to_string(sensor_.width) + "x" + std::to_string(sensor_.height) + " sensor");
  if (!(std::isfinite(c.exposure_us) && c.exposure_us > 0))
    throw Error(id_ + ": exposure " + formatNumber(c.exposure_us) + " us is not positive");
  if (!std::isfinite(c.gain)) throw Error(id_ + ": gain is not a number");
  if (c.trigger_mode == TriggerMode::Hardware && c.trigger_line.empty())
    throw Error(id_ + ": hardware trigger mode needs a trigger line");
  config_ = doConfigure(c);
}

void Camera::start() {
  if (started_) return;
  doStart();
  started_ = true;
}

void Camera::stop() {
  if (!started_) return;
  started_ = false;
  doStop();
}

void Camera::trigger(int pattern_index) {
  if (!started_) throw Error(id_ + ": trigger while stopped");
  if (config_.trigger_mode != TriggerMode::Software)
    throw Error(id_ + ": trigger() needs software trigger mode (configured: " +
                std::string(triggerModeName(config_.trigger_mode)) + ")");
  doTrigger(pattern_index);
}

std::optional<Frame> Camera::grab(std::chrono::milliseconds timeout) {
  if (!started_) throw Error(id_ + ": grab while stopped");
  std::optional<Frame> frame = doGrab(timeout);
  if (!frame) return frame;
  if (frame->width() != config_.width || frame->height() != config_.height ||
      frame->pixel_format != config_.pixel_format)
    throw Error(id_ + ": frame " + std::to_string(frame->id) + " is " +
                std::to_string(frame->width()) + "x" + std::to_string(frame->height()) + " " +
                std::string(pixelFormatName(frame->pixel_format)) + ", but the camera is set to " +
                std::to_string(config_.width) + "x" + std::to_string(config_.height) + " " +
                std::string(pixelFormatName(config_.pixel_format)));
  if (std::holds_alternative<Image8>(frame->image) != (frame->pixel_format == PixelFormat::Mono8))
    throw Error(id_ + ": frame " + std::to_string(frame->id) + " holds " +
                (std::holds_alternative<Image8>(frame->image) ? "8" : "16") + "-bit samples for " +
                std::string(pixelFormatName(frame->pixel_format)));
  ++stats_.frames;
  return frame;
}

CameraStats Camera::stats() const {
  CameraStats out = stats_;
  addTransportCounts(out);
  return out;
}

}  // namespace gridscan::drivers
