// captureFrameSet: one PatternSequence run on a projector and a camera, into the FrameSet that
// decoding reads (and `gridscan decode` replays); CaptureSession: the same for each view of a scan,
// the devices kept acquiring between views. Host-stepped (the default) or projector-run
// (CaptureOptions::projector_run): one code path, so the view scanner, the daemon and calibration
// capture choose the mode by their options alone.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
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
  // How often the pattern was taken again because its frame arrived broken (host-stepped only).
  int retakes = 0;
  // The pattern the camera says the frame shows, drivers::Frame::kUnknownPattern when it cannot
  // tell (the simulation can; a real camera cannot).
  int pattern_index = drivers::Frame::kUnknownPattern;
  // Host CLOCK_REALTIME, ns, of the capture's steps for this pattern (its last take when
  // retaken), where a pattern's time goes: show() returned, trigger() returned (in hardware
  // trigger mode, when show() fired it: shown_ns), and grab() returned the frame. With the
  // frame's host_timestamp_ns (its arrival, as the camera stamps it) and device_timestamp_ns
  // (the exposure, on the device's clock) they split a pattern into trigger, exposure, transfer
  // and copy. Projector-run: shown_ns and triggered_ns are 0 (the projector's clock runs the
  // patterns; the host does not see them).
  std::int64_t shown_ns = 0;
  std::int64_t triggered_ns = 0;
  std::int64_t grabbed_ns = 0;
};

struct CaptureOptions {
  // How long a pattern's frame may take from its trigger: the exposure plus the transfer.
  std::chrono::milliseconds frame_timeout{2000};
  // A frame that arrives broken (drivers::FrameIncomplete: packets lost on the wire) is withheld
  // by the camera; its pattern is shown and triggered again, up to this many times, before the
  // capture fails.
  int retakes_per_pattern = 2;
  // Set: the projector runs the sequence at this timing (projector-run mode) instead of the host
  // stepping it. The camera must be in hardware trigger mode, fired by the projector's trigger out.
  std::optional<drivers::RunTiming> projector_run;
};

// A projector-run frame is paired with its pattern when its timestamp, relative to the first
// frame's, is within this share of a period of k * period: wide enough for a host-timed schedule's
// jitter (and host timestamps' transfer jitter), narrow enough that a frame one period off (a
// missed pulse) is never taken for its neighbour.
constexpr double kRunTimingTolerance = 0.4;

// CaptureSession: both devices kept acquiring across the views of a scan, so that a view costs its
// patterns and not a restart (an Aravis stream is made anew at each start, 40-85 ms, and a camera
// just started may look for its first trigger only after an idle wait). Made once per scan, after
// the camera is configured; capture() takes one view, stop() ends the session.
//
// The constructor checks the camera's trigger mode and the options (errors as captureFrameSet
// says), stops both devices, loads `sequence` on the projector and starts both; frames and
// patterns of an earlier run are dropped. The devices are borrowed: nothing else may drive them
// until the session is stopped or destroyed, which stops both.
//
// Each capture() first drains what the camera holds (a frame no trigger of the view asked for),
// then pairs and checks every frame as captureFrameSet says; a frame that still reached the host
// before its pattern was shown (a stale one, past the drain) is an error, as within a view. A
// projector-run view restarts the projector before its run, since a backend may refuse a run
// while the last one winds down; the camera keeps acquiring. A capture that throws stops both
// devices, so nothing of a broken view is left in them; the next capture() starts them afresh.
class CaptureSession {
 public:
  CaptureSession(drivers::Projector& projector, drivers::Camera& camera,
                 const PatternSequence& sequence, const CaptureOptions& options = {});
  ~CaptureSession();
  CaptureSession(const CaptureSession&) = delete;
  CaptureSession& operator=(const CaptureSession&) = delete;

  // One view. The frame set's metadata and `records` as captureFrameSet's.
  FrameSet capture(const PatchMetadata& metadata = {}, std::vector<FrameRecord>* records = nullptr);

  // Stops both devices, the camera first (it may be mid-exposure on the projector's light); a
  // device's error is thrown. A no-op when stopped.
  void stop();
  // Both devices started by the session (false after stop() or a failed capture).
  bool running() const { return running_; }

 private:
  void begin();
  void stopQuietly();
  void drain();

  drivers::Projector& projector_;
  drivers::Camera& camera_;
  PatternSequence sequence_;
  CaptureOptions options_;
  bool running_ = false;
  bool ran_ = false;  // a projector run was made since the projector started
};

// One view by a CaptureSession of its own: loads `sequence` on the projector, starts both devices
// afresh (frames and patterns of an earlier run are dropped), then for each pattern k: show(k),
// trigger the camera (software trigger mode; in hardware trigger mode the projector's trigger out
// fires it) and grab. Both devices are borrowed for the call and stopped when it returns or
// throws; after a good capture a failing stop is the capture's error.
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
// Projector-run (options.projector_run): the camera starts, then projector.run(timing); the
// projector fires the camera at each pattern and the host only grabs, waiting up to frame_timeout
// plus one period per frame. Frames are paired by order and checked by timestamp and frame id: the
// k-th frame's timestamp (the device's where the camera has one, i.e. the first frame's is not 0;
// else the host's) less the first frame's must be within kRunTimingTolerance periods of
// k * period, and its id must follow the previous frame's with no frame lost before it
// (Frame::lost_before). A frame one or more periods late means a trigger pulse without a frame: the
// error names the pattern whose frame is missing and how late the next frame came ("pattern 7 of 12
// (...): no frame for its trigger pulse: the frame after pattern 6's came 20.0 ms later, 2.0
// periods"); a missing last frame is a timeout naming its pattern. The first frame anchors the
// timing, so a missed first pulse shows as a missing last frame (and, where the camera tells the
// pattern, as frame 0 showing pattern 1). Nothing is retaken in this mode: the projector runs the
// whole sequence on its own, so one pattern cannot be shown again; a broken frame fails the capture
// and the caller takes the whole view again. Errors also for a camera not in hardware trigger mode,
// a projector without the projector-run mode, and timing the projector cannot keep.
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
