// The in-process simulated camera: a Camera that images a sim::VirtualRig. Frame k shows what the
// projector showed at trigger k: trigger() takes a snapshot of the rig and grab() renders it, so
// the projector may move on at once. In hardware trigger mode it follows the rig's trigger line
// ("Line0"), and free-running it images whatever is shown at 25 frames/s (the Aravis fake camera's
// default rate). Device timestamps are the exposure's start: a hardware-triggered frame's is its
// pulse's. Frame ids count from 1 and are the frames' noise seeds (sim::Shot).
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>

#include "drivers/camera.h"
#include "sim/virtual_rig/virtual_rig.h"

namespace gridscan::drivers {

class SimulatedCamera final : public Camera {
 public:
  // Software triggers a camera holds before it refuses more, as a real one runs out of buffers.
  static constexpr std::size_t kMaxPendingTriggers = 16;
  static constexpr std::chrono::milliseconds kFreeRunPeriod{40};
  static constexpr const char* kTriggerLine = "Line0";

  // `rig` is borrowed and must outlive the camera.
  SimulatedCamera(std::string id, const sim::VirtualRig& rig);

 private:
  CameraConfig doConfigure(const CameraConfig& config) override;
  void doStart() override;
  void doStop() override;
  // Records what the rig shows now; the argument is ignored, since this camera sees the projector.
  void doTrigger(int pattern_index) override;
  std::optional<Frame> doGrab(std::chrono::milliseconds timeout) override;

  Frame image(const sim::VirtualRig::Showing& showing,
              std::chrono::steady_clock::time_point exposed);

  const sim::VirtualRig& rig_;
  std::deque<sim::VirtualRig::Showing> pending_;  // software triggers not yet grabbed, oldest first
  std::uint64_t last_pulse_ = 0;  // hardware mode: the last trigger-line pulse imaged
  std::chrono::steady_clock::time_point next_free_run_;
  std::uint64_t next_frame_id_ = 1;
  const std::chrono::steady_clock::time_point opened_ = std::chrono::steady_clock::now();
};

// The shot a simulated camera renders for a frame: what `showing` shows, through `config`'s region,
// pixel format, exposure and gain, with the frame id as the noise seed. Tests re-render frames by
// it.
sim::Shot shotOf(const CameraConfig& config, const sim::VirtualRig::Showing& showing,
                 std::uint64_t frame_id);

}  // namespace gridscan::drivers
