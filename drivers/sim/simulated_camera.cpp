#include "drivers/sim/simulated_camera.h"

#include <algorithm>
#include <string>
#include <thread>
#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::drivers {

SimulatedCamera::SimulatedCamera(std::string id, const sim::VirtualRig& rig)
    : Camera(std::move(id)), rig_(rig) {
  CameraConfig initial;
  initial.width = rig_.imager().width();
  initial.height = rig_.imager().height();
  initial.trigger_line = kTriggerLine;
  init({initial.width, initial.height}, initial);
}

CameraConfig SimulatedCamera::doConfigure(const CameraConfig& c) {
  sim::Imager::checkSettings(id(), c.exposure_us, c.gain);
  if (c.trigger_mode == TriggerMode::Hardware && c.trigger_line != kTriggerLine)
    throw Error(id() + ": trigger line '" + c.trigger_line + "' does not exist (the simulated " +
                "projector's trigger output is wired to " + kTriggerLine + ")");
  // Showing a pattern pulses the line: one rising edge per pattern, no falling edge to tell.
  if (c.trigger_mode == TriggerMode::Hardware && c.trigger_edge != TriggerEdge::Rising)
    throw Error(id() + ": trigger line '" + c.trigger_line + "' on the " +
                std::string(triggerEdgeName(c.trigger_edge)) +
                " edge is not offered (the simulated projector's pulses trigger on the rising "
                "edge only)");
  return c;
}

void SimulatedCamera::doStart() {
  pending_.clear();
  last_pulse_ = rig_.lastPulse();  // pulses before start() found no camera listening
  next_free_run_ = std::chrono::steady_clock::now();
}

void SimulatedCamera::doStop() {
  pending_.clear();
}

void SimulatedCamera::doTrigger(int /*pattern_index*/) {
  if (pending_.size() >= kMaxPendingTriggers)
    throw Error(id() + ": " + std::to_string(kMaxPendingTriggers) +
                " triggered frames are not grabbed yet; trigger refused");
  pending_.push_back(rig_.showing());
}

std::optional<Frame> SimulatedCamera::doGrab(std::chrono::milliseconds timeout) {
  const auto now = std::chrono::steady_clock::now();
  switch (config().trigger_mode) {
    case TriggerMode::Software: {
      if (pending_.empty()) {
        // Nothing is exposing, so nothing can arrive; wait as a real camera would.
        std::this_thread::sleep_for(timeout);
        return std::nullopt;
      }
      const sim::VirtualRig::Showing showing = std::move(pending_.front());
      pending_.pop_front();
      return image(showing, std::chrono::steady_clock::now());
    }
    case TriggerMode::Hardware: {
      const auto pulse = rig_.waitForPulse(last_pulse_, now + timeout);
      if (!pulse) return std::nullopt;
      last_pulse_ = pulse->number;
      // Stamped when the pulse fired, as a camera stamps the start of its exposure.
      return image(pulse->showing, pulse->time);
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
      return image(rig_.showing(), std::chrono::steady_clock::now());
    }
  }
  return std::nullopt;
}

sim::Shot shotOf(const CameraConfig& config, const sim::VirtualRig::Showing& showing,
                 std::uint64_t frame_id) {
  sim::Shot shot;
  shot.sequence = showing.sequence;
  shot.pattern = showing.pattern;
  shot.view = showing.view;
  shot.noise_seed = frame_id;
  shot.exposure_us = config.exposure_us;
  shot.gain_db = config.gain;
  shot.pixel_format = config.pixel_format;
  shot.offset_x = config.offset_x;
  shot.offset_y = config.offset_y;
  shot.width = config.width;
  shot.height = config.height;
  return shot;
}

Frame SimulatedCamera::image(const sim::VirtualRig::Showing& showing,
                             std::chrono::steady_clock::time_point exposed) {
  const sim::Shot shot = shotOf(config(), showing, next_frame_id_);
  Frame frame;
  frame.id = next_frame_id_++;
  frame.device_timestamp_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(exposed - opened_).count();
  frame.host_timestamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count();
  frame.pattern_index = showing.pattern.value_or(Frame::kUnknownPattern);
  frame.pixel_format = config().pixel_format;
  frame.image = rig_.imager().render(shot);
  return frame;
}

}  // namespace gridscan::drivers
