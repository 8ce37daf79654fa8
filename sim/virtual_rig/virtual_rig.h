// VirtualRig: a simulated rig in operation, the state the simulated devices share. The projector
// side writes what is shown and where the turntable stands (as a PatternScreen); the camera side
// reads it at each trigger and images it with the Imager. Showing a pattern also pulses the
// projector's trigger line, which a camera in hardware trigger mode follows, as a DLP projector's
// trigger output drives a real one. run() plays a whole sequence on the rig's own thread, as a
// projector in projector-run mode does, pulsing the line at each pattern.
//
// The line is an emulated wire, and dropPulses() injects a fault on it: a simulation of a broken
// contact, where the projector fires a pulse that no camera sees.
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
#include <set>
#include <thread>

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
  // One pulse of the trigger line as cameras see it, numbered from 1 (pulses the wire dropped
  // take no number), what it lit, and when the projector fired it. For a run that is the
  // schedule's time (t0 + k * period): the simulated projector keeps time as a projector's own
  // hardware does, and the host thread that plays the schedule may wake late on a loaded machine,
  // which delays when cameras see the pulse, never what it lit or the time it carries.
  struct Pulse {
    std::uint64_t number = 0;
    Showing showing;
    std::chrono::steady_clock::time_point time;
  };
  // Pulses kept for cameras that have not caught up; older ones are lost, as a real camera loses
  // triggers it is too slow for.
  static constexpr std::size_t kPulseHistory = 64;

  // The shortest run period the rig keeps by default: its thread sleeps to absolute times, and a
  // Linux thread wakes within a fraction of a millisecond of them on a host that is not
  // overloaded, so 1 ms leaves the schedule real; shorter would be a fiction.
  static constexpr std::chrono::microseconds kShortestRunPeriod{1000};

  // Validates the rig (gridscan::Error).
  VirtualRig(const RigSpec& rig, Scene scene) : imager_(rig, std::move(scene)) {}
  // Aborts a run and joins its thread.
  ~VirtualRig() override;
  VirtualRig(const VirtualRig&) = delete;
  VirtualRig& operator=(const VirtualRig&) = delete;

  void load(const PatternSequence& sequence) override;
  // Throws gridscan::Error for a view outside the scene or a pattern outside the sequence. A view
  // shown for the first time is ray-cast here, by the caller, so that frames never wait for it.
  void show(std::optional<int> pattern, int view) override;
  // Throws gridscan::Error for no sequence, a view outside the scene, or a period shorter than
  // shortestRunPeriod(); the view is ray-cast before the run begins.
  void run(std::chrono::microseconds exposure, std::chrono::microseconds period, int view) override;
  // Raises the shortest period run() accepts, for a camera that cannot follow faster pulses
  // (gridscan-simcam's looks for a trigger at a fixed rate).
  void setShortestRunPeriod(std::chrono::microseconds period);
  std::chrono::microseconds shortestRunPeriod() const;

  // Fault injection on the emulated wire: the pulses the projector fires with these numbers
  // (counted from 1 over the rig's life, firedPulses()) never reach a camera.
  void dropPulses(const std::set<std::uint64_t>& fired_numbers);
  std::uint64_t firedPulses() const;

  Showing showing() const;
  std::uint64_t lastPulse() const;
  // The oldest kept pulse numbered above `after`, waiting until `deadline`; std::nullopt if none
  // came. A number beyond after + 1 means pulses were lost.
  std::optional<Pulse> waitForPulse(std::uint64_t after,
                                    std::chrono::steady_clock::time_point deadline) const;

  const Imager& imager() const { return imager_; }

 private:
  void abortRun();
  void play(std::chrono::microseconds exposure, std::chrono::microseconds period, int view,
            std::chrono::steady_clock::time_point t0);
  // With mutex_ held: shows it and, for a pattern, fires a pulse.
  void light(std::optional<int> pattern, int view, std::chrono::steady_clock::time_point when);

  Imager imager_;
  mutable std::mutex mutex_;
  mutable std::condition_variable pulsed_;
  Showing showing_;
  std::uint64_t last_pulse_ = 0;
  std::deque<Pulse> pulses_;
  std::uint64_t fired_ = 0;
  std::set<std::uint64_t> dropped_;
  std::chrono::microseconds shortest_run_period_ = kShortestRunPeriod;
  bool abort_run_ = false;
  std::condition_variable run_aborted_;
  std::thread runner_;
};

}  // namespace gridscan::sim
