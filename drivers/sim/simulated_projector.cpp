#include "drivers/sim/simulated_projector.h"

#include <utility>

#include "pipeline/core/error.h"

namespace gridscan::drivers {

SimulatedProjector::SimulatedProjector(std::string id, sim::PatternScreen& screen)
    : Projector(std::move(id), {.host_stepped = true, .projector_run = true}), screen_(screen) {}

SimulatedProjector::SimulatedProjector(std::string id, std::unique_ptr<sim::PatternScreen> screen)
    : Projector(std::move(id), {.host_stepped = true, .projector_run = true}),
      owned_screen_(std::move(screen)),
      screen_(*owned_screen_) {}

SimulatedProjector::~SimulatedProjector() {
  // Going dark may fail (the simcam process is gone); a destructor has no one to tell.
  try {
    stop();
  } catch (const Error&) {
  }
}

void SimulatedProjector::doLoad(const PatternSequence& sequence) {
  try {
    screen_.load(sequence);
  } catch (const Error& e) {
    throw Error(id() + ": " + e.what());
  }
}

void SimulatedProjector::doStart() {
  publish(std::nullopt, view_);
}

void SimulatedProjector::doStop() {
  publish(std::nullopt, view_);
}

void SimulatedProjector::doShow(int pattern_index) {
  publish(pattern_index, view_);
}

void SimulatedProjector::doRun(const RunTiming& timing) {
  try {
    screen_.run(timing.exposure, timing.period, view_);
  } catch (const Error& e) {
    throw Error(id() + ": " + e.what());
  }
}

void SimulatedProjector::setView(int view) {
  publish(showing(), view);
  view_ = view;
}

void SimulatedProjector::publish(std::optional<int> pattern, int view) {
  try {
    screen_.show(pattern, view);
  } catch (const Error& e) {
    throw Error(id() + ": " + e.what());
  }
}

}  // namespace gridscan::drivers
