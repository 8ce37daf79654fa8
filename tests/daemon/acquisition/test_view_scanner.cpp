// The acquisition library on the in-process simulated devices: a captured view is, frame for frame,
// what the simulator renders directly, so it decodes to the same patch; the capture fills in the
// metadata and leaves the devices stopped; a camera that delivers anything but its pattern's frame
// is caught, naming the pattern; and a capture session keeps both devices acquiring across views,
// each view's frames exactly its patterns', stray frames drained, a failed view restarting them.
#include <gtest/gtest.h>

#include <chrono>
#include <deque>
#include <memory>
#include <optional>

#include "daemon/acquisition/sequence_capture.h"
#include "daemon/acquisition/view_scanner.h"
#include "drivers/factory.h"
#include "drivers/sim/simulated_camera.h"
#include "drivers/sim/simulated_projector.h"
#include "pipeline/core/error.h"
#include "sim/frame_set_render.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/virtual_rig.h"
#include "tests/support/error_text.h"
#include "tests/support/frame_check.h"
#include "tests/support/same_bits.h"

namespace gridscan::acquisition {
namespace {

using drivers::Camera;
using drivers::CameraConfig;
using drivers::Frame;
using drivers::TriggerMode;
using gridscan::testing::errorOf;
using gridscan::testing::sameBits;
using std::chrono::milliseconds;

constexpr const char* kScene = "sphere-on-plane";

// Bit for bit, NaNs included.
void expectSamePatch(const DepthPatch& a, const DepthPatch& b) {
  EXPECT_TRUE(sameBits(a.depth(), b.depth()));
  ASSERT_TRUE(a.confidence() && b.confidence());
  EXPECT_TRUE(sameBits(*a.confidence(), *b.confidence()));
  ASSERT_TRUE(a.texture() && b.texture());
  EXPECT_TRUE(sameBits(*a.texture(), *b.texture()));
}

class Acquisition : public ::testing::Test {
 protected:
  const sim::RigSpec spec_ = sim::withSensor(sim::RigSpec{}, 320, 256);
  sim::VirtualRig rig_{spec_, sim::namedScene(kScene)};
  const drivers::DeviceContext context_{&rig_};
  std::unique_ptr<drivers::Projector> projector_ = drivers::makeProjector("sim", context_);
  std::unique_ptr<drivers::Camera> camera_ = drivers::makeCamera("sim", context_);
  const PatternSequence sequence_;

  // The direct render path: every pattern rendered by the simulator with the noise seeds the
  // camera used (its frame ids, which the capture checked are consecutive).
  FrameSet direct(const std::vector<FrameRecord>& records) const {
    const sim::ViewRenderer renderer(spec_, sim::namedScene(kScene), 0);
    return sim::renderFrameSet(renderer, sequence_, records.front().frame_id);
  }
};

TEST_F(Acquisition, AViewIsWhatTheSimulatorRendersAndDecodesToTheSamePatch) {
  ViewScanner scanner(*projector_, *camera_, spec_.model(), sequence_);
  PatchMetadata metadata;
  metadata.scan_id = 42;
  metadata.view = 0;
  std::vector<FrameRecord> records;
  const FrameSet captured = scanner.capture(metadata, &records);
  ASSERT_EQ(records.size(), std::size_t(sequence_.count()));
  const FrameSet rendered = direct(records);
  ASSERT_EQ(captured.frames.size(), rendered.frames.size());
  for (std::size_t k = 0; k < captured.frames.size(); ++k)
    EXPECT_TRUE(sameBits(captured.frames[k], rendered.frames[k])) << "pattern " << k;
  EXPECT_EQ(captured.bit_depth, 8);
  EXPECT_EQ(captured.metadata.scan_id, 42u);
  EXPECT_EQ(captured.metadata.pattern, sequence_.text());
  EXPECT_EQ(captured.metadata.exposure_us, camera_->config().exposure_us);
  EXPECT_GT(captured.metadata.timestamp_ns, 0);
  EXPECT_LE(captured.metadata.timestamp_ns, records.front().host_timestamp_ns);
  // Each pattern's steps in the order the host took them: shown, triggered, frame arrived,
  // grabbed.
  for (std::size_t k = 0; k < records.size(); ++k) {
    const FrameRecord& r = records[k];
    EXPECT_LE(captured.metadata.timestamp_ns, r.shown_ns) << "pattern " << k;
    EXPECT_LE(r.shown_ns, r.triggered_ns) << "pattern " << k;
    EXPECT_LE(r.triggered_ns, r.grabbed_ns) << "pattern " << k;
    EXPECT_LE(r.host_timestamp_ns, r.grabbed_ns) << "pattern " << k;
  }

  const DepthPatch patch = scanner.decode(captured);
  expectSamePatch(patch, scanner.decoder().decode(rendered));
  EXPECT_GT(patch.validCount(), patch.depth().size() / 2) << "the scene fills most of the view";
  EXPECT_EQ(patch.metadata().scan_id, 42u);

  EXPECT_FALSE(camera_->started());
  EXPECT_FALSE(projector_->started());
  EXPECT_FALSE(rig_.showing().pattern) << "the projector is dark after the capture";
}

TEST_F(Acquisition, AHardwareTriggeredCameraFollowsTheProjectorsTriggerOut) {
  CameraConfig config = camera_->config();
  config.trigger_mode = TriggerMode::Hardware;
  config.pixel_format = PixelFormat::Mono12;
  camera_->configure(config);
  std::vector<FrameRecord> records;
  const FrameSet captured = captureFrameSet(*projector_, *camera_, sequence_, {}, {}, &records);
  EXPECT_EQ(captured.bit_depth, 12);
  sim::RigSpec twelve = spec_;
  twelve.camera.bit_depth = 12;
  const sim::ViewRenderer renderer(twelve, sim::namedScene(kScene), 0);
  const FrameSet rendered = sim::renderFrameSet(renderer, sequence_, records.front().frame_id);
  for (std::size_t k = 0; k < captured.frames.size(); ++k)
    EXPECT_TRUE(sameBits(captured.frames[k], rendered.frames[k])) << "pattern " << k;
}

TEST_F(Acquisition, EachCaptureStartsAfreshAndFramesKeepCounting) {
  std::vector<FrameRecord> first, second;
  captureFrameSet(*projector_, *camera_, sequence_, {}, {}, &first);
  // A trigger left over from before must not become the next capture's first frame.
  camera_->start();
  projector_->start();
  projector_->show(3);
  camera_->trigger(3);
  const FrameSet again = captureFrameSet(*projector_, *camera_, sequence_, {}, {}, &second);
  EXPECT_GT(second.front().frame_id, first.back().frame_id);
  const FrameSet rendered = direct(second);
  for (std::size_t k = 0; k < again.frames.size(); ++k)
    EXPECT_TRUE(sameBits(again.frames[k], rendered.frames[k])) << "pattern " << k;
}

TEST_F(Acquisition, AFreeRunningCameraOrAnotherSizeThanTheRigsIsRefused) {
  CameraConfig config = camera_->config();
  config.trigger_mode = TriggerMode::FreeRun;
  camera_->configure(config);
  EXPECT_EQ(errorOf([&] { captureFrameSet(*projector_, *camera_, sequence_); }),
            "sim: a free-running camera's frames cannot be paired with patterns; configure "
            "software or hardware trigger");

  config = camera_->config();
  config.trigger_mode = TriggerMode::Software;
  config.width = 160;
  camera_->configure(config);
  EXPECT_EQ(errorOf([&] { ViewScanner(*projector_, *camera_, spec_.model(), sequence_); }),
            "sim: the camera delivers 160x256 frames, but the rig model's camera is 320x256");
}

// A simulated camera made to lie, as a broken camera or link would: it wraps the real simulated
// camera and, at one pattern of a host-stepped capture, delivers something else than that
// pattern's frame. No real camera lies on demand, so a wrapper is the way to show that the
// acquisition catches each lie.
class LyingCamera final : public Camera {
 public:
  enum class Lie {
    kImagesAnotherPattern,       // the frame shows the previous pattern (it fired too early)
    kDropsAFrame,                // no frame comes (lost on the way)
    kSkipsAFrameId,              // a frame was lost before this one, which arrives in its place
    kRepeatsTheLastFrame,        // the previous frame again
    kDeliversAnEarlierExposure,  // a frame exposed before the pattern was shown (a stray trigger)
    kArrivesBroken,              // `times` frames of the pattern arrive broken (lost packets)
  };

  LyingCamera(const sim::VirtualRig& rig, Lie lie, int at_pattern, int times = 1)
      : Camera("liar"), rig_(rig), inner_("sim", rig), lie_(lie), at_(at_pattern), times_(times) {
    init(inner_.sensor(), inner_.config());
  }

 private:
  CameraConfig doConfigure(const CameraConfig& c) override {
    inner_.configure(c);
    return inner_.config();
  }
  void doStart() override {
    inner_.start();
    triggered_.clear();
  }
  void doStop() override { inner_.stop(); }
  void doTrigger(int k) override {
    inner_.trigger(k);
    triggered_.push_back(k);
  }

  std::optional<Frame> doGrab(milliseconds timeout) override {
    // A grab answers the oldest trigger not yet answered; with none (the capture draining the
    // camera before a view) nothing can come.
    if (triggered_.empty()) return inner_.grab(timeout);
    const int k = triggered_.front();
    triggered_.pop_front();
    std::optional<Frame> frame = inner_.grab(timeout);
    if (lie_ == Lie::kArrivesBroken) {
      // The simulated camera sees the projector, so the pattern's frame is known by its index.
      if (frame && frame->pattern_index == at_ && broken_ < times_) {
        ++broken_;
        ++counts().incomplete;
        throw drivers::FrameIncomplete("liar: frame " + std::to_string(frame->id) +
                                       " is broken: missing packets");
      }
      return frame;
    }
    if (frame && k == at_) frame = lie(std::move(*frame), k);
    if (frame) {
      frame->id += id_offset_;
      last_ = *frame;
    }
    return frame;
  }

  std::optional<Frame> lie(Frame frame, int k) {
    switch (lie_) {
      case Lie::kImagesAnotherPattern: {
        sim::Shot shot;
        shot.sequence = rig_.showing().sequence;
        shot.pattern = k - 1;
        shot.noise_seed = frame.id;
        shot.width = frame.width();
        shot.height = frame.height();
        frame.image = rig_.imager().render(shot);
        frame.pattern_index = k - 1;
        return frame;
      }
      case Lie::kDropsAFrame:
        return std::nullopt;
      case Lie::kSkipsAFrameId:
        id_offset_ = 1;
        return frame;
      // In these two the camera cannot see the projector, so it labels the frame with the pattern
      // of the trigger it answers, as the Aravis backend does; the ids and the clock must tell.
      case Lie::kRepeatsTheLastFrame:
        last_->pattern_index = k;
        return last_;
      case Lie::kDeliversAnEarlierExposure:
        // Triggered stray right after the previous frame, it arrived along with it.
        frame.host_timestamp_ns = last_->host_timestamp_ns;
        return frame;
      case Lie::kArrivesBroken:
        break;
    }
    return frame;
  }

  const sim::VirtualRig& rig_;
  drivers::SimulatedCamera inner_;
  Lie lie_;
  int at_;
  int times_;
  int broken_ = 0;
  std::deque<int> triggered_;
  std::uint64_t id_offset_ = 0;
  std::optional<Frame> last_;
};

TEST_F(Acquisition, ACameraThatLiesIsCaughtNamingThePattern) {
  using Lie = LyingCamera::Lie;
  // Pattern 5 of the default sequence: the second period's second step.
  const std::string pattern = "liar: pattern 5 of 12 (phase, u axis, period 22 px, step 1): ";
  const struct {
    Lie lie;
    std::string says;
  } cases[] = {
      {Lie::kImagesAnotherPattern, "the camera's frame 6 shows pattern 4"},
      {Lie::kDropsAFrame, "no frame within 300 ms of its trigger"},
      {Lie::kSkipsAFrameId,
       "frame id 7 does not follow 5, the previous pattern's: frames were lost or came out of "
       "order"},
      {Lie::kRepeatsTheLastFrame,
       "the camera delivered frame 5 again (it was the previous "
       "pattern's)"},
      {Lie::kDeliversAnEarlierExposure, "frame 6 reached the host "},
  };
  CaptureOptions options;
  options.frame_timeout = milliseconds(300);
  for (const auto& c : cases) {
    LyingCamera camera(rig_, c.lie, 5);
    const std::string error =
        errorOf([&] { captureFrameSet(*projector_, camera, sequence_, {}, options); });
    EXPECT_EQ(error.rfind(pattern + c.says, 0), 0u) << error;
    EXPECT_FALSE(camera.started()) << error;
    EXPECT_FALSE(projector_->started()) << error;
    EXPECT_FALSE(rig_.showing().pattern) << "the projector went dark: " << error;
  }
  LyingCamera early(rig_, Lie::kDeliversAnEarlierExposure, 5);
  EXPECT_NE(errorOf([&] {
              captureFrameSet(*projector_, early, sequence_, {}, options);
            }).find("before the pattern was shown: it is the frame of an earlier trigger"),
            std::string::npos);
  LyingCamera honest(rig_, Lie::kDropsAFrame, sequence_.count());  // lies past the last pattern
  EXPECT_NO_THROW(captureFrameSet(*projector_, honest, sequence_, {}, options));
}

// A broken frame is withheld and its pattern taken again; the retaken frame's id is past the
// broken ones', so nothing else in the capture moves. Once the retakes are spent the capture fails.
TEST_F(Acquisition, ABrokenFrameIsTakenAgainAndNeverUsed) {
  CaptureOptions options;
  options.frame_timeout = milliseconds(300);
  LyingCamera twice(rig_, LyingCamera::Lie::kArrivesBroken, 5, 2);
  std::vector<FrameRecord> records;
  const FrameSet captured = captureFrameSet(*projector_, twice, sequence_, {}, options, &records);
  ASSERT_EQ(records.size(), std::size_t(sequence_.count()));
  for (int k = 0; k < sequence_.count(); ++k) {
    EXPECT_EQ(records[k].retakes, k == 5 ? 2 : 0) << "pattern " << k;
    if (k > 0) {
      EXPECT_EQ(records[k].frame_id, records[k - 1].frame_id + (k == 5 ? 3 : 1)) << "pattern " << k;
    }
  }
  EXPECT_EQ(twice.stats().incomplete, 2u);
  EXPECT_EQ(twice.stats().frames, std::uint64_t(sequence_.count()));

  // Each kept frame is its pattern's, rendered with its own frame id as the noise seed.
  for (int k = 0; k < sequence_.count(); ++k) {
    sim::Shot shot = drivers::shotOf(twice.config(), rig_.showing(), records[k].frame_id);
    shot.sequence = std::make_shared<const PatternSequence>(sequence_);
    shot.pattern = k;
    EXPECT_TRUE(sameBits(captured.frames[k], rig_.imager().render(shot))) << "pattern " << k;
  }

  LyingCamera thrice(rig_, LyingCamera::Lie::kArrivesBroken, 5, 3);
  EXPECT_EQ(errorOf([&] { captureFrameSet(*projector_, thrice, sequence_, {}, options); }),
            "liar: pattern 5 of 12 (phase, u axis, period 22 px, step 1): its frame arrived broken "
            "3 times (liar: frame 8 is broken: missing packets)");
  EXPECT_FALSE(thrice.started());
  EXPECT_FALSE(projector_->started());

  options.retakes_per_pattern = -1;
  EXPECT_EQ(errorOf([&] { captureFrameSet(*projector_, thrice, sequence_, {}, options); }),
            "capture options: retakes_per_pattern -1 is negative");
}

// A scan's views from one CaptureSession, on a scene of three views that the turntable (the
// projector's setView, as the simulated stage turns it) changes between captures.
class Session : public ::testing::Test {
 protected:
  static constexpr const char* kViews = "sphere-on-plane:views=3";
  const sim::RigSpec spec_ = sim::withSensor(sim::RigSpec{}, 160, 128);
  sim::VirtualRig rig_{spec_, sim::namedScene(kViews)};
  sim::Imager truth_{spec_, sim::namedScene(kViews)};  // the test's own, not the camera's
  drivers::SimulatedProjector projector_{"sim", rig_};
  drivers::SimulatedCamera camera_{"sim", rig_};
  const PatternSequence sequence_;

  // Each frame re-rendered from its own id: pattern k of `view`, and no other.
  void expectExactly(const FrameSet& set, const std::vector<FrameRecord>& records, int view,
                     const std::string& what) const {
    ASSERT_EQ(set.frames.size(), std::size_t(sequence_.count())) << what;
    ASSERT_EQ(records.size(), set.frames.size()) << what;
    const sim::Shot shot = drivers::shotOf(
        camera_.config(), {std::make_shared<const PatternSequence>(sequence_), std::nullopt, view},
        0);
    for (int k = 0; k < sequence_.count(); ++k) {
      Frame frame;
      frame.id = records[k].frame_id;
      frame.image = set.frames[k];
      EXPECT_EQ(testing::patternShown(frame, truth_, shot, k), k) << what << ", pattern " << k;
    }
  }
};

TEST_F(Session, EachViewOfAScanIsExactlyItsPatternsWhileBothDevicesKeepAcquiring) {
  ASSERT_TRUE(testing::patternsDistinct(
      truth_,
      drivers::shotOf(camera_.config(),
                      {std::make_shared<const PatternSequence>(sequence_), std::nullopt, 0}, 0)));
  CaptureSession session(projector_, camera_, sequence_);
  std::optional<std::uint64_t> last_id;
  for (int view = 0; view < 6; ++view) {
    projector_.setView(view % 3);
    std::vector<FrameRecord> records;
    PatchMetadata metadata;
    metadata.view = std::uint32_t(view);
    const FrameSet set = session.capture(metadata, &records);
    const std::string what = "view " + std::to_string(view);
    expectExactly(set, records, view % 3, what);
    EXPECT_EQ(set.metadata.view, std::uint32_t(view));
    EXPECT_EQ(set.metadata.pattern, sequence_.text());
    // Nothing was dropped or repeated between views: the camera never stopped.
    if (last_id) {
      EXPECT_EQ(records.front().frame_id, *last_id + 1) << what;
    }
    last_id = records.back().frame_id;
    EXPECT_TRUE(session.running()) << what;
    EXPECT_TRUE(camera_.started()) << what;
    EXPECT_TRUE(projector_.started()) << what;
  }
  EXPECT_EQ(camera_.stats().frames, 6u * std::uint64_t(sequence_.count()));
  session.stop();
  EXPECT_FALSE(session.running());
  EXPECT_FALSE(camera_.started());
  EXPECT_FALSE(projector_.started());
  EXPECT_FALSE(rig_.showing().pattern) << "the projector is dark once the session stops";
}

TEST_F(Session, AStrayFrameBetweenViewsIsDrainedNotPaired) {
  CaptureSession session(projector_, camera_, sequence_);
  std::vector<FrameRecord> first, second;
  session.capture({}, &first);
  // A trigger no view asked for, its frame waiting in the camera when the next view begins.
  camera_.trigger(3);
  const FrameSet set = session.capture({}, &second);
  expectExactly(set, second, 0, "after the stray frame");
  EXPECT_EQ(second.front().frame_id, first.back().frame_id + 2) << "the stray frame took an id";
  EXPECT_EQ(camera_.stats().frames, 2u * std::uint64_t(sequence_.count()) + 1);
}

TEST_F(Session, AFailedViewStopsBothDevicesAndTheNextViewStartsThemAfresh) {
  CaptureOptions options;
  options.frame_timeout = milliseconds(300);
  // Pattern 5's frame arrives broken three times in the first view, then never again.
  LyingCamera camera(rig_, LyingCamera::Lie::kArrivesBroken, 5, 3);
  CaptureSession session(projector_, camera, sequence_, options);
  EXPECT_EQ(errorOf([&] { session.capture(); }),
            "liar: pattern 5 of 12 (phase, u axis, period 22 px, step 1): its frame arrived broken "
            "3 times (liar: frame 8 is broken: missing packets)");
  EXPECT_FALSE(session.running());
  EXPECT_FALSE(camera.started());
  EXPECT_FALSE(projector_.started());
  EXPECT_FALSE(rig_.showing().pattern);
  std::vector<FrameRecord> records;
  const FrameSet set = session.capture({}, &records);
  EXPECT_TRUE(session.running());
  EXPECT_TRUE(camera.started());
  // The liar's configuration is the simulated camera's default, as camera_'s is.
  expectExactly(set, records, 0, "after the restart");
}

TEST_F(Session, ItRefusesWhatCaptureFrameSetRefusesAndStopsTheDevicesWhenDestroyed) {
  CameraConfig config = camera_.config();
  config.trigger_mode = TriggerMode::FreeRun;
  camera_.configure(config);
  EXPECT_EQ(errorOf([&] { CaptureSession session(projector_, camera_, sequence_); }),
            "sim: a free-running camera's frames cannot be paired with patterns; configure "
            "software or hardware trigger");
  EXPECT_FALSE(camera_.started());
  config.trigger_mode = TriggerMode::Software;
  camera_.configure(config);
  {
    CaptureSession session(projector_, camera_, sequence_);
    session.capture();
    EXPECT_TRUE(camera_.started());
  }
  EXPECT_FALSE(camera_.started());
  EXPECT_FALSE(projector_.started());
  EXPECT_FALSE(rig_.showing().pattern);
}

}  // namespace
}  // namespace gridscan::acquisition
