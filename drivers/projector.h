// Projector: the interface every projector backend implements (DLPC350 over USB HID, a GPIO-
// triggered projector, the simulation). Load a PatternSequence, start, show pattern k, stop.
//
// Ownership as for Camera: the maker owns it (std::unique_ptr from the factory); it owns its device
// handle and goes dark in its destructor. Driven from one thread at a time. Errors are
// gridscan::Error whose message starts with id().
#pragma once

#include <optional>
#include <string>

#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::drivers {

class Projector {
 public:
  virtual ~Projector() = default;
  Projector(const Projector&) = delete;
  Projector& operator=(const Projector&) = delete;

  // The URI it was made from ("sim", "simcam:127.0.0.1"): names it in errors and logs.
  virtual const std::string& id() const = 0;

  // Only while stopped. The projector keeps what it needs (a DLPC350 uploads the images), so the
  // caller's sequence need not outlive the call.
  virtual void load(const PatternSequence& sequence) = 0;
  // The loaded sequence's pattern count, 0 before load().
  virtual int patternCount() const = 0;

  // start() needs a loaded sequence and leaves the projector dark until show(); stop() goes dark
  // and is a no-op when stopped.
  virtual void start() = 0;
  virtual void stop() = 0;
  virtual bool started() const = 0;

  // Started only; k in 0..patternCount()-1. Returns once pattern k is what a camera triggered from
  // now on sees.
  virtual void show(int pattern_index) = 0;
  // The pattern on the screen, std::nullopt while dark.
  virtual std::optional<int> showing() const = 0;

 protected:
  Projector() = default;
};

}  // namespace gridscan::drivers
