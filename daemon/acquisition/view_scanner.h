// ViewScanner: one view at a time from a projector and a camera to a DepthPatch. capture() runs the
// sequence on the devices (captureFrameSet), or session() keeps them acquiring across the views of
// a scan (CaptureSession); decode() turns its FrameSet into a patch through a
// FringeDecoder made once, for the rig model and the sequence. The daemon, `gridscan demo` and
// calibration capture take this path.
//
// The devices are borrowed and must outlive the scanner. capture() drives them, from one thread;
// decode() is const and may run on other threads meanwhile, so that the next view is captured
// while the last one decodes.
#pragma once

#include "daemon/acquisition/sequence_capture.h"
#include "drivers/camera.h"
#include "drivers/projector.h"
#include "pipeline/core/depth_patch.h"
#include "pipeline/core/rig_model.h"
#include "pipeline/decode/fringe_decoder.h"

namespace gridscan::acquisition {

struct ScanOptions {
  CaptureOptions capture;
  DecodeOptions decode;
};

class ViewScanner {
 public:
  // Throws gridscan::Error when the rig model or the options are invalid, the sequence does not fit
  // the rig's projector, or the camera's region is not the size of the rig model's camera.
  ViewScanner(drivers::Projector& projector, drivers::Camera& camera, const RigModel& rig,
              const PatternSequence& sequence, const ScanOptions& options = {});

  // One view's frames, paired and checked (captureFrameSet says how it fails, and what `records`
  // receives).
  FrameSet capture(const PatchMetadata& metadata = {}, std::vector<FrameRecord>* records = nullptr);
  // The devices started for several views of the scanner's sequence and capture options, each
  // checked as capture()'s (CaptureSession says how a session runs and fails).
  CaptureSession session();
  // The view's patch, with the frame set's metadata. `maps`, when given, is filled as well (the
  // decoder then takes its row passes, which are slower).
  DepthPatch decode(const FrameSet& frames, DecodeMaps* maps = nullptr) const;

  const FringeDecoder& decoder() const { return decoder_; }

 private:
  drivers::Projector& projector_;
  drivers::Camera& camera_;
  ScanOptions options_;
  FringeDecoder decoder_;
};

}  // namespace gridscan::acquisition
