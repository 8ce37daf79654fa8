// VirtualRig: a simulated rig in operation, the state the simulated devices share. The projector
// side writes what is shown and where the turntable stands (as a PatternScreen); the camera side
// reads it at each trigger and images it with the Imager. Showing a pattern also pulses the
// projector's trigger line, which a camera in hardware trigger mode follows, as a DLP projector's
// trigger output drives a real one.
//
// Ownership: whoever sets up the simulation owns the virtual rig; the simulated camera and
// projector borrow it, so it must outlive both. Thread-safe: they may run on different threads.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>

#include "sim/virtual_rig/imager.h"
#include "sim/virtual_rig/pattern_screen.h"

namespace gridscan::sim {

class VirtualRig final : public PatternScreen {
 public:
  struct Showing {
    std::shared_ptr<const PatternSequence> sequence;
    std::optional<int> pattern;  // std::nullopt while dark
    int view = 0;
  };
  // One pulse of the trigger line, numbered from 1, and what it lit.
  struct Pulse {
    std::uint64_t number = 0;
    Showing showing;
  };
  // Pulses kept for cameras that have not caught up; older ones are lost, as a real camera loses
  // triggers it is too slow for.
  static constexpr std::size_t kPulseHistory = 64;

  // Validates the rig (gridscan::Error).
  VirtualRig(const RigSpec& rig, Scene scene) : imager_(rig, std::move(scene)) {}

  void load(const PatternSequence& sequence) override;
  // Throws gridscan::Error for a view outside the scene or a pattern outside the sequence. A view
  // shown for the first time is ray-cast here, by the caller, so that frames never wait for it.
  void show(std::optional<int> pattern, int view) override;

  Showing showing() const;
  std::uint64_t lastPulse() const;
  // The oldest kept pulse numbered above `after`, waiting until `deadline`; std::nullopt if none
  // came. A number beyond after + 1 means pulses were lost.
  std::optional<Pulse> waitForPulse(std::uint64_t after,
                                    std::chrono::steady_clock::time_point deadline) const;

  const Imager& imager() const { return imager_; }

 private:
  Imager imager_;
  mutable std::mutex mutex_;
  mutable std::condition_variable pulsed_;
  Showing showing_;
  std::uint64_t last_pulse_ = 0;
  std::deque<Pulse> pulses_;
};

}  // namespace gridscan::sim
