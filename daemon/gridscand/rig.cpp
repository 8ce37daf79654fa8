#include "daemon/gridscand/rig.h"

#include "drivers/factory.h"
#include "pipeline/core/error.h"
#include "pipeline/io/calibration_file.h"

namespace gridscan::daemon {
namespace {

bool simulated(const std::string& uri) {
  return uri == "sim" || uri.starts_with("sim:");
}

// Runs `open`, prefixing its error with the config key it came from.
template <typename F>
auto named(const DaemonConfig& config, const std::string& key, F open) {
  try {
    return open();
  } catch (const Error& e) {
    throw Error(config.source + ": " + key + ": " + e.what());
  }
}

}  // namespace

void checkFitsProjector(const PatternSequence& sequence, const RigModel& model) {
  const CameraIntrinsics& p = model.projector.intrinsics;
  if (sequence.spec().width != p.width || sequence.spec().height != p.height)
    throw Error("the pattern is for a " + std::to_string(sequence.spec().width) + "x" +
                std::to_string(sequence.spec().height) + " projector, the rig's is " +
                std::to_string(p.width) + "x" + std::to_string(p.height) +
                " (set size=" + std::to_string(p.width) + "x" + std::to_string(p.height) + ")");
}

Rig openRig(const DaemonConfig& config) {
  const DevicesConfig& d = config.devices;
  Rig rig;
  if (simulated(d.camera) || simulated(d.projector) || simulated(d.stage))
    rig.simulation = named(config, "simulation.scene", [&] {
      return drivers::makeSimulation({.scene = config.simulation.scene,
                                      .sensor_width = config.simulation.sensor_width,
                                      .sensor_height = config.simulation.sensor_height});
    });
  drivers::DeviceContext context;
  if (rig.simulation) context.virtual_rig = rig.simulation->rig.get();
  rig.projector = named(config, "devices.projector",
                        [&] { return drivers::makeProjector(d.projector, context); });
  rig.camera =
      named(config, "devices.camera", [&] { return drivers::makeCamera(d.camera, context); });
  context.projector = rig.projector.get();
  if (!d.stage.empty())
    rig.stage =
        named(config, "devices.stage", [&] { return drivers::makeStage(d.stage, context); });

  if (d.calibration.empty()) {
    if (!simulated(d.camera))
      throw Error(config.source + ": devices.calibration: camera '" + d.camera +
                  "' is not simulated, so the rig needs a calibration file (a gridscan-rig JSON)");
    rig.model = rig.simulation->model;
    rig.model_source = "the simulation's true model";
  } else {
    rig.model = named(config, "devices.calibration", [&] { return loadRig(d.calibration); });
    rig.model_source = d.calibration;
  }
  rig.sequence = named(config, "scan.pattern", [&] {
    const PatternSequence sequence = PatternSequence::parse(config.scan.pattern);
    checkFitsProjector(sequence, rig.model);
    return sequence;
  });
  named(config, "scan.exposure_us", [&] {
    drivers::CameraConfig camera = rig.camera->config();
    camera.exposure_us = config.scan.exposure_us;
    rig.camera->configure(camera);
    return 0;
  });
  return rig;
}

}  // namespace gridscan::daemon
