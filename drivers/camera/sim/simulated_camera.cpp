#include "drivers/camera/sim/simulated_camera.h"

#include <algorithm>
#include <string>
#include <thread>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::drivers {

SimulatedCamera::SimulatedCamera(std::string id, const SimRigState& rig)
    : id_(std::move(id)), rig_(rig) {
  config_.width = sensor().width;
  config_.height = sensor().height;
  config_.trigger_line = kTriggerLine;
}

void SimulatedCamera::configure(const CameraConfig& c) {
  if (started_) throw Error(id_ + ": configure while started (stop first)");
  const SensorSize s = sensor();
  if (c.width < 1 || c.height < 1 || c.offset_x < 0 || c.offset_y < 0 ||
      c.offset_x + c.width > s.width || c.offset_y + c.height > s.height)
    throw Error(id_ + ": region " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                " at (" + std::to_string(c.offset_x) + ", " + std::to_string(c.offset_y) +
                ") does not fit the " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                " sensor");
  if (!(c.exposure_us >= SimImager::kMinExposureUs && c.exposure_us <= SimImager::kMaxExposureUs))
    throw Error(id_ + ": exposure " + std::to_string(c.exposure_us) +
                " us is outside 10 .. 10000000 us");
  if (!(c.gain >= 0 && c.gain <= SimImager::kMaxGainDb))
    throw Error(id_ + ": gain " + std::to_string(c.gain) + " dB is outside 0 .. 10 dB");
  if (c.trigger_mode == TriggerMode::Hardware && c.trigger_line != kTriggerLine)
    throw Error(id_ + ": trigger line '" + c.trigger_line + "' does not exist (the simulated " +
                "projector's trigger output is wired to " + kTriggerLine + ")");
  config_ = c;
}

void SimulatedCamera::start() {
  if (started_) return;
  started_ = true;
  pending_.clear();
  last_pulse_ = rig_.lastPulse();  // pulses before start() found no camera listening
  next_free_run_ = std::chrono::steady_clock::now();
}

void SimulatedCamera::stop() {
  started_ = false;
  pending_.clear();
}

void SimulatedCamera::trigger(int /*pattern_index*/) {
  if (!started_) throw Error(id_ + ": trigger while stopped");
  if (config_.trigger_mode != TriggerMode::Software)
    throw Error(id_ + ": trigger() needs software trigger mode (configured: " +
                std::string(triggerModeName(config_.trigger_mode)) + ")");
  if (pending_.size() >= kMaxPendingTriggers)
    throw Error(id_ + ": " + std::to_string(kMaxPendingTriggers) +
                " triggered frames are not grabbed yet; trigger refused");
  pending_.push_back(rig_.showing());
}

std::optional<Frame> SimulatedCamera::grab(std::chrono::milliseconds timeout) {
  if (!started_) throw Error(id_ + ": grab while stopped");
  const auto now = std::chrono::steady_clock::now();
  switch (config_.trigger_mode) {
    case TriggerMode::Software: {
      if (pending_.empty()) {
        // Nothing is exposing, so nothing can arrive; wait as a real camera would.
        std::this_thread::sleep_for(timeout);
        return std::nullopt;
      }
      const SimRigState::Showing showing = std::move(pending_.front());
      pending_.pop_front();
      return image(showing);
    }
    case TriggerMode::Hardware: {
      const auto pulse = rig_.waitForPulse(last_pulse_, now + timeout);
      if (!pulse) return std::nullopt;
      last_pulse_ = pulse->number;
      return image(pulse->showing);
    }
    case TriggerMode::FreeRun: {
      // A slow grabber gets the latest image, not a backlog: the sensor does not queue frames.
      const auto due = std::max(next_free_run_, now);
      if (due > now + timeout) {
        std::this_thread::sleep_for(timeout);
        return std::nullopt;
      }
      std::this_thread::sleep_until(due);
      next_free_run_ = due + kFreeRunPeriod;
      return image(rig_.showing());
    }
  }
  return std::nullopt;
}

Frame SimulatedCamera::image(const SimRigState::Showing& showing) {
  SimShot shot;
  shot.sequence = showing.sequence;
  shot.pattern = showing.pattern;
  shot.view = showing.view;
  shot.noise_seed = next_frame_id_;
  shot.exposure_us = config_.exposure_us;
  shot.gain_db = config_.gain;
  shot.pixel_format = config_.pixel_format;
  shot.offset_x = config_.offset_x;
  shot.offset_y = config_.offset_y;
  shot.width = config_.width;
  shot.height = config_.height;

  Frame frame;
  frame.id = next_frame_id_++;
  frame.device_timestamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                  std::chrono::steady_clock::now() - opened_)
                                  .count();
  frame.host_timestamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count();
  frame.pattern_index = showing.pattern.value_or(Frame::kUnknownPattern);
  frame.pixel_format = config_.pixel_format;
  frame.image = rig_.imager().render(shot);
  return frame;
}

std::unique_ptr<Camera> makeSimulatedCamera(std::string_view argument,
                                            const DeviceContext& context) {
  if (!argument.empty())
    throw Error("camera 'sim:" + std::string(argument) +
                "': the simulated camera takes no argument");
  if (!context.sim_rig)
    throw Error("camera 'sim': no simulated rig to image (DeviceContext::sim_rig is not set)");
  return std::make_unique<SimulatedCamera>("sim", *context.sim_rig);
}

}  // namespace gridscan::drivers
