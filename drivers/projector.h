// Projector: what every projector backend is (DLPC350 over USB HID, a GPIO-triggered projector,
// the simulation). Load a PatternSequence, start, then either the host steps (show pattern k) or
// the projector runs the whole sequence on its own clock, firing its trigger out at each pattern;
// stop. The state rules are checked here, once, before a backend's do*() is called.
//
// Ownership as for Camera: the maker owns it (std::unique_ptr from the factory); it owns its device
// handle and goes dark in its destructor. Driven from one thread at a time. Errors are
// gridscan::Error whose message starts with id().
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <utility>

#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::drivers {

// The ways a projector can run a loaded sequence; a backend has one or both.
struct ProjectorModes {
  bool host_stepped = false;   // show(k)
  bool projector_run = false;  // run(timing)
};

// A projector-run sequence: every pattern once, in order, lit for `exposure` at intervals of
// `period`, with a trigger-out pulse at the start of each.
struct RunTiming {
  std::chrono::microseconds exposure{10000};
  std::chrono::microseconds period{10000};
};

class Projector {
 public:
  virtual ~Projector() = default;
  Projector(const Projector&) = delete;
  Projector& operator=(const Projector&) = delete;

  // The URI it was made from ("sim", "simcam:127.0.0.1"): names it in errors and logs.
  const std::string& id() const { return id_; }

  // Only while stopped. The projector keeps what it needs (a DLPC350 uploads the images), so the
  // caller's sequence need not outlive the call.
  void load(const PatternSequence& sequence);
  // The loaded sequence's pattern count, 0 before load().
  int patternCount() const { return pattern_count_; }

  // start() needs a loaded sequence and leaves the projector dark until show(); it is a no-op when
  // started. stop() goes dark and is a no-op when stopped; the projector counts as stopped even
  // when the device fails to go dark (the error is still thrown).
  void start();
  void stop();
  bool started() const { return started_; }

  // Started only; k in 0..patternCount()-1. Returns once pattern k is what a camera triggered from
  // now on sees.
  void show(int pattern_index);
  // The pattern on the screen, std::nullopt while dark (and while the projector runs, since the
  // host no longer knows).
  std::optional<int> showing() const { return showing_; }

  const ProjectorModes& modes() const { return modes_; }

  // Started only, projector-run mode: starts a run of the loaded sequence and returns once it has
  // begun; the projector goes dark after the last pattern. Throws naming the field when `timing`
  // is not positive, its exposure exceeds its period, or the device cannot keep it. stop() aborts
  // a run.
  void run(const RunTiming& timing);

 protected:
  Projector(std::string id, ProjectorModes modes) : id_(std::move(id)), modes_(modes) {}

 private:
  virtual void doLoad(const PatternSequence& sequence) = 0;
  // Both leave the projector dark.
  virtual void doStart() = 0;
  virtual void doStop() = 0;
  // A backend overrides those of its modes.
  virtual void doShow(int pattern_index);
  virtual void doRun(const RunTiming& timing);

  std::string id_;
  ProjectorModes modes_;
  int pattern_count_ = 0;
  bool started_ = false;
  std::optional<int> showing_;
};

}  // namespace gridscan::drivers
