// The in-process simulated camera: a Camera that images a SimRigState. Frame k shows what the
// projector showed at trigger k: trigger() takes a snapshot of the rig and grab() renders it, so
// the projector may move on at once. In hardware trigger mode it follows the rig's trigger line
// ("Line0"), and free-running it images whatever is shown at 25 frames/s (the Aravis fake camera's
// default rate).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>

#include "drivers/camera.h"
#include "drivers/device_context.h"
#include "drivers/sim/sim_rig_state.h"

namespace gridscan::drivers {

class SimulatedCamera final : public Camera {
 public:
  // Software triggers a camera holds before it refuses more, as a real one runs out of buffers.
  static constexpr std::size_t kMaxPendingTriggers = 16;
  static constexpr std::chrono::milliseconds kFreeRunPeriod{40};
  static constexpr const char* kTriggerLine = "Line0";

  // `rig` is borrowed and must outlive the camera.
  SimulatedCamera(std::string id, const SimRigState& rig);

  const std::string& id() const override { return id_; }
  SensorSize sensor() const override { return rig_.imager().sensor(); }
  const CameraConfig& config() const override { return config_; }
  void configure(const CameraConfig& config) override;
  void start() override;
  void stop() override;
  bool started() const override { return started_; }
  // Records what the rig shows now; the argument is ignored, since this camera sees the projector.
  void trigger(int pattern_index) override;
  std::optional<Frame> grab(std::chrono::milliseconds timeout) override;

 private:
  Frame image(const SimRigState::Showing& showing);

  std::string id_;
  const SimRigState& rig_;
  CameraConfig config_;
  bool started_ = false;
  std::deque<SimRigState::Showing> pending_;  // software triggers not yet grabbed, oldest first
  std::uint64_t last_pulse_ = 0;              // hardware mode: the last trigger-line pulse imaged
  std::chrono::steady_clock::time_point next_free_run_;
  std::uint64_t next_frame_id_ = 1;
  const std::chrono::steady_clock::time_point opened_ = std::chrono::steady_clock::now();
};

// The factory's "sim": a SimulatedCamera on context.sim_rig (gridscan::Error when there is none, or
// given an argument).
std::unique_ptr<Camera> makeSimulatedCamera(std::string_view argument,
                                            const DeviceContext& context);

}  // namespace gridscan::drivers
