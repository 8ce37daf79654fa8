// The acquisition library through real GigE Vision: gridscan-simcam's camera through the Aravis
// backend and its projector through the control port capture a view that is, frame for frame,
// what the simulator renders directly, so it decodes to the same patch; over a lossy link too.
#include <gtest/gtest.h>

#include <iostream>
#include <memory>
#include <variant>

#include "daemon/acquisition/view_scanner.h"
#include "drivers/factory.h"
#include "sim/frame_set_render.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/view_renderer.h"
#include "tests/support/same_bits.h"
#include "tests/support/simcam_process.h"

namespace gridscan::acquisition {
namespace {

using gridscan::testing::sameBits;
using gridscan::testing::SimcamProcess;

// The simcam's projector and, through the Aravis backend, its camera, set to the rig's exposure.
struct GigeDevices {
  explicit GigeDevices(const sim::RigSpec& rig) {
    drivers::CameraConfig config = camera->config();
    config.exposure_us = rig.camera.exposure_us;
    config.gain = 0;
    camera->configure(config);
  }
  std::unique_ptr<drivers::Projector> projector =
      drivers::makeProjector(std::string("simcam:") + SimcamProcess::kAddress);
  std::unique_ptr<drivers::Camera> camera =
      drivers::makeCamera(std::string("aravis:") + SimcamProcess::kAddress);
};

TEST(AcquisitionOverGige, AViewIsWhatTheSimulatorRendersAndDecodesToTheSamePatch) {
  const SimcamProcess simcam;
  ASSERT_EQ(simcam.setup().sensor, "160x128");
  const sim::RigSpec rig = sim::withSensor(sim::RigSpec{}, 160, 128);

  const GigeDevices devices(rig);
  drivers::Projector* const projector = devices.projector.get();
  drivers::Camera* const camera = devices.camera.get();

  const PatternSequence sequence;
  ViewScanner scanner(*projector, *camera, rig.model(), sequence);
  std::vector<FrameRecord> records;
  const FrameSet captured = scanner.capture({}, &records);

  // The simcam seeds each frame's noise with its GigE Vision block id, which the capture checked
  // are consecutive.
  const sim::ViewRenderer renderer(rig, sim::namedScene(simcam.setup().scene), 0);
  const FrameSet rendered = sim::renderFrameSet(renderer, sequence, records.front().frame_id);
  ASSERT_EQ(captured.frames.size(), rendered.frames.size());
  for (std::size_t k = 0; k < captured.frames.size(); ++k)
    EXPECT_TRUE(
        sameBits(std::get<Image8>(captured.frames[k]), std::get<Image8>(rendered.frames[k])))
        << "pattern " << k << ", frame " << records[k].frame_id;

  const DepthPatch patch = scanner.decode(captured);
  const DepthPatch direct = scanner.decoder().decode(rendered);
  EXPECT_TRUE(sameBits(patch.depth(), direct.depth()));
  EXPECT_TRUE(sameBits(*patch.confidence(), *direct.confidence()));
  EXPECT_GT(patch.validCount(), patch.depth().size() / 2);
  EXPECT_FALSE(camera->started());
  EXPECT_FALSE(projector->started());
}

// Over a link that loses GVSP packets (1%: about one frame in six of 17 packets arrives broken),
// a view is still exactly the simulator's: each broken frame is withheld and its pattern retaken,
// and each kept frame is its pattern's render with its own block id as the noise seed. Ten retakes
// a pattern make a failed view (eleven broken in a row, about 0.16^11) practically impossible.
TEST(AcquisitionOverGige, ALossyLinkStillGivesTheSimulatorsViewByRetakingBrokenFrames) {
  testing::SimcamSetup setup;
  setup.extra_args = {"--gvsp-lost-ratio", "0.01"};
  const SimcamProcess simcam(setup);
  const sim::RigSpec rig = sim::withSensor(sim::RigSpec{}, 160, 128);

  const GigeDevices devices(rig);
  drivers::Projector* const projector = devices.projector.get();
  drivers::Camera* const camera = devices.camera.get();

  const PatternSequence sequence;
  ScanOptions options;
  options.capture.retakes_per_pattern = 10;
  ViewScanner scanner(*projector, *camera, rig.model(), sequence, options);
  const sim::ViewRenderer renderer(rig, sim::namedScene(simcam.setup().scene), 0);
  int retakes = 0;
  for (int view = 0; view < 3; ++view) {
    std::vector<FrameRecord> records;
    const FrameSet captured = scanner.capture({}, &records);
    ASSERT_EQ(captured.frames.size(), std::size_t(sequence.count()));
    for (int k = 0; k < sequence.count(); ++k) {
      retakes += records[k].retakes;
      EXPECT_TRUE(sameBits(captured.frames[k], renderer.render(sequence, k, records[k].frame_id)))
          << "view " << view << ", pattern " << k << ", frame " << records[k].frame_id;
    }
  }
  const drivers::CameraStats stats = camera->stats();
  std::cout << "[ lossy    ] 3 views over a 1% lossy link: " << stats.frames << " frames kept, "
            << retakes << " retaken (" << stats.incomplete << " broken), packets missing "
            << stats.packets_missing << "\n";
  EXPECT_EQ(stats.frames, std::uint64_t(3 * sequence.count()));
  EXPECT_EQ(stats.incomplete, std::uint64_t(retakes)) << "every broken frame was retaken";
}

}  // namespace
}  // namespace gridscan::acquisition
