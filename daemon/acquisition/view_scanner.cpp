#include "daemon/acquisition/view_scanner.h"

#include <string>

#include "pipeline/core/error.h"

namespace gridscan::acquisition {

ViewScanner::ViewScanner(drivers::Projector& projector, drivers::Camera& camera,
                         const RigModel& rig, const PatternSequence& sequence,
                         const ScanOptions& options)
    : projector_(projector),
      camera_(camera),
      options_(options),
      decoder_(rig, sequence, options.decode) {
  const drivers::CameraConfig& c = camera.config();
  const CameraIntrinsics& model = rig.camera->intrinsics();
  if (c.width != model.width || c.height != model.height)
    throw Error(camera.id() + ": the camera delivers " + std::to_string(c.width) + "x" +
                std::to_string(c.height) + " frames, but the rig model's camera is " +
                std::to_string(model.width) + "x" + std::to_string(model.height));
}

FrameSet ViewScanner::capture(const PatchMetadata& metadata, std::vector<FrameRecord>* records) {
  return captureFrameSet(projector_, camera_, decoder_.sequence(), metadata, options_.capture,
                         records);
}

CaptureSession ViewScanner::session() {
  return CaptureSession(projector_, camera_, decoder_.sequence(), options_.capture);
}

DepthPatch ViewScanner::decode(const FrameSet& frames, DecodeMaps* maps) const {
  return decoder_.decode(frames, maps);
}

}  // namespace gridscan::acquisition
