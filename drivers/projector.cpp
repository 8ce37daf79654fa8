#include "drivers/projector.h"

#include <string>

#include "pipeline/core/error.h"

namespace gridscan::drivers {

void Projector::load(const PatternSequence& sequence) {
  if (started_) throw Error(id_ + ": load while started (stop first)");
  doLoad(sequence);
  pattern_count_ = sequence.count();
}

void Projector::start() {
  if (started_) return;
  if (pattern_count_ == 0) throw Error(id_ + ": start before a pattern sequence was loaded");
  doStart();
  started_ = true;
  showing_.reset();
}

void Projector::stop() {
  if (!started_) return;
  started_ = false;
  showing_.reset();
  doStop();
}

void Projector::show(int pattern_index) {
  if (!started_) throw Error(id_ + ": show while stopped");
  if (!modes_.host_stepped)
    throw Error(id_ + ": the projector cannot be stepped by the host; it runs sequences (run())");
  if (pattern_index < 0 || pattern_index >= pattern_count_)
    throw Error(id_ + ": pattern " + std::to_string(pattern_index) + " is outside 0.." +
                std::to_string(pattern_count_ - 1) + " of the loaded sequence");
  doShow(pattern_index);
  showing_ = pattern_index;
}

void Projector::run(const RunTiming& timing) {
  if (!started_) throw Error(id_ + ": run while stopped");
  if (!modes_.projector_run)
    throw Error(id_ + ": the projector cannot run a sequence on its own; step it with show()");
  if (timing.exposure.count() <= 0 || timing.period.count() <= 0)
    throw Error(id_ + ": run timing: exposure " + std::to_string(timing.exposure.count()) +
                " us and period " + std::to_string(timing.period.count()) +
                " us must both be positive");
  if (timing.exposure > timing.period)
    throw Error(id_ + ": run timing: exposure " + std::to_string(timing.exposure.count()) +
                " us is longer than the period " + std::to_string(timing.period.count()) + " us");
  showing_.reset();
  doRun(timing);
}

// Unreachable through the checks above, which refuse a mode the backend does not declare.
void Projector::doShow(int) {
  throw Error(id_ + ": show() is not implemented by this backend");
}

void Projector::doRun(const RunTiming&) {
  throw Error(id_ + ": run() is not implemented by this backend");
}

}  // namespace gridscan::drivers
