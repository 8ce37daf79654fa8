// Rig: the devices a config names, opened, with the rig model decoding uses and the pattern
// sequence. When a device is simulated ("sim"), the in-process virtual rig they share comes first,
// so that it outlives them.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "daemon/config/daemon_config.h"
#include "drivers/camera.h"
#include "drivers/projector.h"
#include "drivers/simulation.h"
#include "drivers/stage.h"
#include "pipeline/core/rig_model.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::daemon {

struct Rig {
  std::optional<drivers::Simulation> simulation;
  std::unique_ptr<drivers::Projector> projector;
  std::unique_ptr<drivers::Camera> camera;
  std::unique_ptr<drivers::Stage> stage;  // null without one
  RigModel model;
  std::string model_source;  // the calibration file, or "the simulation's true model"
  PatternSequence sequence;
};

// Throws gridscan::Error naming the config key and its value when a device does not open, the
// calibration does not load, or the pattern does not fit the projector.
Rig openRig(const DaemonConfig& config);

// Throws gridscan::Error when `sequence` is made for another size than the rig model's projector
// (the config's pattern and a scan's sequence alike).
void checkFitsProjector(const PatternSequence& sequence, const RigModel& model);

}  // namespace gridscan::daemon
