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
  if (pattern_index < 0 || pattern_index >= pattern_count_)
    throw Error(id_ + ": pattern " + std::to_string(pattern_index) + " is outside 0.." +
                std::to_string(pattern_count_ - 1) + " of the loaded sequence");
  doShow(pattern_index);
  showing_ = pattern_index;
}

}  // namespace gridscan::drivers
