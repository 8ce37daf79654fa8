// captureFrameSet: one PatternSequence run on a projector and a camera, host-stepped, into the
// FrameSet that decoding reads (and `gridscan decode` replays).
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "drivers/camera.h"
#include "drivers/projector.h"
#include "pipeline/core/depth_patch.h"
#include "pipeline/core/pixel_format.h"
#include "pipeline/decode/frame_set.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::acquisition {

// What the capture knows of the frame it paired with one pattern.
struct FrameRecord {
  std::uint64_t frame_id = 0;
  std::int64_t device_timestamp_ns = 0;
  std::int64_t host_timestamp_ns = 0;
  // How often the pattern was taken again because its frame arrived broken.
  int retakes = 0;
};

struct CaptureOptions {
  // How long a pattern's frame may take from its trigger: the exposure plus the transfer.
  std::chrono::milliseconds frame_timeout{2000};
  // A frame that arrives broken (drivers::FrameIncomplete: packets lost on the wire) is withheld
  // by the camera; its pattern is shown and triggered again, up to this many times, before the
  // capture fails.
  int retakes_per_pattern = 2;
};

// Loads `sequence` on the projector, starts both devices afresh (frames and patterns of an earlier
// run are dropped), then for each pattern k: show(k), trigger the camera (software trigger mode;
// in hardware trigger mode the projector's trigger out fires it) and grab. Both devices are
// borrowed for the call and stopped when it returns or throws.
//
// A broken frame is taken again (CaptureOptions::retakes_per_pattern); each broken frame took an
// id of its own, so the retaken frame's id must be that many past the previous pattern's. Each
// frame is paired with its pattern and checked. gridscan::Error, naming the camera and the pattern
// (index and what it is), when a frame is missing (none within frame_timeout), late (it reached the
// host before its pattern was shown: the frame of an earlier trigger), out of order (its frame id
// does not follow the previous frame's: lost, repeated or reordered), or for another pattern (a
// camera that sees the projector, the simulation, says which); also when the camera free-runs
// (nothing pairs its frames with patterns), when a pattern's frames stay broken after every retake,
// and for the devices' own errors.
//
// The frame set's metadata is `metadata` with timestamp_ns (when the capture started), the
// camera's exposure and the sequence's text filled in. `records`, when given, receives each
// pattern's FrameRecord, in the sequence's order.
FrameSet captureFrameSet(drivers::Projector& projector, drivers::Camera& camera,
                         const PatternSequence& sequence, const PatchMetadata& metadata = {},
                         const CaptureOptions& options = {},
                         std::vector<FrameRecord>* records = nullptr);

// The FrameSet bit depth of a camera's pixel format: 8, 12 or 16.
int frameSetBitDepth(PixelFormat format);

}  // namespace gridscan::acquisition
