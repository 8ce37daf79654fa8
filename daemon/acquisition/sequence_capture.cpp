#include "daemon/acquisition/sequence_capture.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"

namespace gridscan::acquisition {
namespace {

std::int64_t realtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// "pattern 5 of 12 (phase, u axis, period 22 px, step 1)": what a user finds in the sequence.
std::string patternName(const PatternSequence& sequence, int k) {
  const PatternInfo& info = sequence.info(k);
  std::string what = "pattern " + std::to_string(k) + " of " + std::to_string(sequence.count()) +
                     " (" + patternKindName(info.kind);
  if (info.kind == PatternKind::kWhite) return what + ")";
  what += std::string(", ") + (info.axis == PatternAxis::kU ? "u" : "v") + " axis, ";
  if (info.kind == PatternKind::kPhase)
    return what + "period " + formatNumber(info.period) + " px, step " + std::to_string(info.step) +
           ")";
  return what + "bit " + std::to_string(info.gray_bit) + ")";
}

// The id `count` frames after `previous`. GigE Vision block ids are 16 bits and skip 0 when they
// wrap; other counters just count.
std::uint64_t idAfter(std::uint64_t previous, int count) {
  for (int i = 0; i < count; ++i) previous = previous == 0xffff ? 1 : previous + 1;
  return previous;
}

// The pattern a camera that sees the projector says the frame shows, when it is not k.
std::optional<std::string> patternProblem(const drivers::Frame& frame, int k) {
  if (frame.pattern_index != drivers::Frame::kUnknownPattern && frame.pattern_index != k)
    return "the camera's frame " + std::to_string(frame.id) + " shows pattern " +
           std::to_string(frame.pattern_index);
  return std::nullopt;
}

// What is wrong with pattern k's frame, or nothing; `previous_id` is the frame id of pattern k - 1.
std::optional<std::string> pairingProblem(const drivers::Frame& frame,
                                          std::optional<std::uint64_t> previous_id, int retakes,
                                          int k, std::int64_t shown_ns) {
  if (auto problem = patternProblem(frame, k)) return problem;
  if (previous_id && frame.id == *previous_id)
    return "the camera delivered frame " + std::to_string(frame.id) +
           " again (it was the previous pattern's)";
  // Each broken frame before this one took an id of its own.
  if (previous_id && frame.id != idAfter(*previous_id, 1 + retakes))
    return "frame id " + std::to_string(frame.id) + " does not follow " +
           std::to_string(*previous_id) + ", the previous pattern's" +
           (retakes ? " (after " + std::to_string(retakes) + " broken)" : std::string()) +
           ": frames were lost or came out of order";
  // One microsecond of slack: Aravis stamps arrivals in microseconds.
  if (frame.host_timestamp_ns + 1000 < shown_ns)
    return "frame " + std::to_string(frame.id) + " reached the host " +
           std::to_string((shown_ns - frame.host_timestamp_ns) / 1000) +
           " us before the pattern was shown: it is the frame of an earlier trigger";
  return std::nullopt;
}

std::string milliseconds(std::int64_t ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f ms", double(ns) / 1e6);
  return text;
}

std::string periods(double count) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f periods", count);
  return text;
}

// What is wrong with the k-th frame of a projector-run capture, or nothing. `first` and `previous`
// are the frames paired with patterns 0 and k - 1 (k > 0).
std::optional<std::string> runPairingProblem(const PatternSequence& sequence,
                                             const drivers::Frame& frame, const FrameRecord& first,
                                             const FrameRecord& previous, int k,
                                             std::int64_t period_ns) {
  if (frame.lost_before > 0)
    return std::to_string(frame.lost_before) + " frame(s) before frame " +
           std::to_string(frame.id) + " were exposed but lost on the way";
  if (frame.id != idAfter(previous.frame_id, 1))
    return "frame id " + std::to_string(frame.id) + " does not follow " +
           std::to_string(previous.frame_id) + ", pattern " + std::to_string(k - 1) +
           "'s: frames were lost or came out of order";
  const bool device_clock = first.device_timestamp_ns != 0;
  const std::int64_t at = device_clock ? frame.device_timestamp_ns : frame.host_timestamp_ns;
  const std::int64_t first_at = device_clock ? first.device_timestamp_ns : first.host_timestamp_ns;
  const std::int64_t previous_at =
      device_clock ? previous.device_timestamp_ns : previous.host_timestamp_ns;
  const std::int64_t offset = at - first_at;
  const std::int64_t gap = at - previous_at;
  const long nearest = std::lround(double(offset) / double(period_ns));
  const std::string clock = device_clock ? "device" : "host";
  if (nearest > k)
    return "no frame for its trigger pulse: the frame after pattern " + std::to_string(k - 1) +
           "'s came " + milliseconds(gap) + " later, " + periods(double(gap) / double(period_ns)) +
           " (" + clock + " timestamps; frame " + std::to_string(frame.id) + " is " +
           (nearest < sequence.count() ? patternName(sequence, int(nearest))
                                       : "past the sequence's end") +
           "'s)";
  if (nearest < k)
    return "frame " + std::to_string(frame.id) + " came " + milliseconds(gap) + " after pattern " +
           std::to_string(k - 1) + "'s, " + periods(double(gap) / double(period_ns)) +
           ": a trigger pulse the projector's schedule does not have (" + clock + " timestamps)";
  const std::int64_t expected = std::int64_t(k) * period_ns;
  if (double(std::llabs(offset - expected)) > kRunTimingTolerance * double(period_ns))
    return "frame " + std::to_string(frame.id) + " came " + milliseconds(offset) +
           " after pattern 0's, not within " +
           milliseconds(std::int64_t(kRunTimingTolerance * double(period_ns))) + " of " +
           milliseconds(expected) + ": it is not on the projector's schedule (" + clock +
           " timestamps)";
  return std::nullopt;
}

FrameRecord recordOf(const drivers::Frame& frame, int retakes, std::int64_t shown_ns,
                     std::int64_t triggered_ns, std::int64_t grabbed_ns) {
  return {frame.id,
          frame.device_timestamp_ns,
          frame.host_timestamp_ns,
          retakes,
          frame.pattern_index,
          shown_ns,
          triggered_ns,
          grabbed_ns};
}

// Host-stepped: show, trigger, grab, pattern by pattern, retaking broken frames.
void stepSequence(drivers::Projector& projector, drivers::Camera& camera,
                  const PatternSequence& sequence, const CaptureOptions& options, FrameSet& set,
                  std::vector<FrameRecord>& paired) {
  const drivers::CameraConfig& config = camera.config();
  std::optional<std::uint64_t> previous_id;
  for (int k = 0; k < sequence.count(); ++k) {
    std::optional<drivers::Frame> frame;
    std::int64_t shown_ns = 0, triggered_ns = 0, grabbed_ns = 0;
    int retakes = 0;
    while (true) {
      projector.show(k);
      shown_ns = realtimeNs();
      triggered_ns = shown_ns;
      if (config.trigger_mode == drivers::TriggerMode::Software) {
        camera.trigger(k);
        triggered_ns = realtimeNs();
      }
      try {
        frame = camera.grab(options.frame_timeout);
        grabbed_ns = realtimeNs();
        break;
      } catch (const drivers::FrameIncomplete& broken) {
        if (retakes == options.retakes_per_pattern)
          throw Error(camera.id() + ": " + patternName(sequence, k) +
                      ": its frame arrived broken " + std::to_string(retakes + 1) + " times (" +
                      broken.what() + ")");
        ++retakes;
      }
    }
    const std::optional<std::string> problem =
        frame ? pairingProblem(*frame, previous_id, retakes, k, shown_ns)
              : "no frame within " + std::to_string(options.frame_timeout.count()) +
                    " ms of its trigger";
    if (problem) throw Error(camera.id() + ": " + patternName(sequence, k) + ": " + *problem);
    previous_id = frame->id;
    paired.push_back(recordOf(*frame, retakes, shown_ns, triggered_ns, grabbed_ns));
    set.frames.push_back(std::move(frame->image));
  }
}

// Projector-run: the projector fires the camera; the host grabs and checks.
void runSequence(drivers::Projector& projector, drivers::Camera& camera,
                 const PatternSequence& sequence, const CaptureOptions& options,
                 const drivers::RunTiming& timing, FrameSet& set,
                 std::vector<FrameRecord>& paired) {
  const std::int64_t period_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(timing.period).count();
  const auto wait =
      options.frame_timeout + std::chrono::ceil<std::chrono::milliseconds>(timing.period);
  projector.run(timing);
  for (int k = 0; k < sequence.count(); ++k) {
    std::optional<drivers::Frame> frame;
    try {
      frame = camera.grab(wait);
    } catch (const drivers::FrameIncomplete& broken) {
      throw Error(camera.id() + ": " + patternName(sequence, k) + ": its frame arrived broken (" +
                  broken.what() +
                  "); a projector-run capture is not retaken pattern by pattern (the projector "
                  "runs the whole sequence), so the view must be taken again");
    }
    const std::int64_t grabbed_ns = realtimeNs();
    std::optional<std::string> problem;
    if (!frame)
      problem = "no frame within " + std::to_string(wait.count()) + " ms" +
                (k ? " after pattern " + std::to_string(k - 1) + "'s" : " of the run's start") +
                " (its trigger pulse was missed or its frame lost)";
    else if (k > 0)
      problem = runPairingProblem(sequence, *frame, paired.front(), paired.back(), k, period_ns);
    if (!problem) problem = patternProblem(*frame, k);
    if (problem) throw Error(camera.id() + ": " + patternName(sequence, k) + ": " + *problem);
    paired.push_back(recordOf(*frame, 0, 0, 0, grabbed_ns));
    set.frames.push_back(std::move(frame->image));
  }
}

}  // namespace

int frameSetBitDepth(PixelFormat format) {
  switch (format) {
    case PixelFormat::Mono8:
      return 8;
    case PixelFormat::Mono12:
      return 12;
    case PixelFormat::Mono16:
      return 16;
  }
  throw Error("pixel format " + std::to_string(int(format)) + " has no frame-set bit depth");
}

CaptureSession::CaptureSession(drivers::Projector& projector, drivers::Camera& camera,
                               const PatternSequence& sequence, const CaptureOptions& options)
    : projector_(projector), camera_(camera), sequence_(sequence), options_(options) {
  begin();
}

CaptureSession::~CaptureSession() {
  stopQuietly();
}

// The checks come first each time: the camera may have been reconfigured while the session was
// stopped.
void CaptureSession::begin() {
  const drivers::CameraConfig& config = camera_.config();
  if (config.trigger_mode == drivers::TriggerMode::FreeRun)
    throw Error(camera_.id() +
                ": a free-running camera's frames cannot be paired with patterns; configure "
                "software or hardware trigger");
  if (options_.projector_run && config.trigger_mode != drivers::TriggerMode::Hardware)
    throw Error(camera_.id() +
                ": a projector-run capture needs the camera in hardware trigger mode " +
                "(the projector's trigger out fires it); it is in " +
                std::string(drivers::triggerModeName(config.trigger_mode)) + " trigger mode");
  if (options_.retakes_per_pattern < 0)
    throw Error("capture options: retakes_per_pattern " +
                std::to_string(options_.retakes_per_pattern) + " is negative");
  camera_.stop();
  projector_.stop();
  projector_.load(sequence_);
  running_ = true;
  ran_ = false;
  try {
    camera_.start();
    projector_.start();
  } catch (...) {
    stopQuietly();
    throw;
  }
}

void CaptureSession::stop() {
  if (!running_) return;
  running_ = false;
  try {
    camera_.stop();
  } catch (const Error&) {
    projector_.stop();
    throw;
  }
  projector_.stop();
}

// While another error is on its way, a failing stop must not replace it.
void CaptureSession::stopQuietly() {
  try {
    stop();
  } catch (...) {
  }
}

// Frames no trigger of the coming view asked for (a stray trigger, one answered twice): they
// would take its patterns' places. A broken one is dropped as well; the camera counted it.
void CaptureSession::drain() {
  for (;;) {
    try {
      if (!camera_.grab(std::chrono::milliseconds(0))) return;
    } catch (const drivers::FrameIncomplete&) {
    }
  }
}

FrameSet CaptureSession::capture(const PatchMetadata& metadata, std::vector<FrameRecord>* records) {
  if (!running_) begin();
  try {
    drain();
    const drivers::CameraConfig& config = camera_.config();
    FrameSet set;
    set.sequence = sequence_;
    set.bit_depth = frameSetBitDepth(config.pixel_format);
    set.metadata = metadata;
    set.metadata.timestamp_ns = realtimeNs();
    set.metadata.exposure_us = config.exposure_us;
    set.metadata.pattern = sequence_.text();
    set.frames.reserve(std::size_t(sequence_.count()));

    std::vector<FrameRecord> paired;
    paired.reserve(std::size_t(sequence_.count()));
    if (options_.projector_run) {
      if (ran_) {
        projector_.stop();
        projector_.start();
      }
      ran_ = true;
      runSequence(projector_, camera_, sequence_, options_, *options_.projector_run, set, paired);
    } else {
      stepSequence(projector_, camera_, sequence_, options_, set, paired);
    }
    set.validate("frames captured by " + camera_.id());
    if (records) *records = std::move(paired);
    return set;
  } catch (...) {
    stopQuietly();
    throw;
  }
}

FrameSet captureFrameSet(drivers::Projector& projector, drivers::Camera& camera,
                         const PatternSequence& sequence, const PatchMetadata& metadata,
                         const CaptureOptions& options, std::vector<FrameRecord>* records) {
  CaptureSession session(projector, camera, sequence, options);
  FrameSet set = session.capture(metadata, records);
  session.stop();
  return set;
}

}  // namespace gridscan::acquisition
