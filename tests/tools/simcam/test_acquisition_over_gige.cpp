// The acquisition library through real GigE Vision: gridscan-simcam's camera through the Aravis
// backend and its projector through the control port capture a view that is, frame for frame,
// what the simulator renders directly, so it decodes to the same patch.
#include <gtest/gtest.h>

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

TEST(AcquisitionOverGige, AViewIsWhatTheSimulatorRendersAndDecodesToTheSamePatch) {
  const SimcamProcess simcam;
  ASSERT_EQ(simcam.setup().sensor, "160x128");
  const sim::RigSpec rig = sim::withSensor(sim::RigSpec{}, 160, 128);

  const auto projector = drivers::makeProjector(std::string("simcam:") + SimcamProcess::kAddress);
  const auto camera = drivers::makeCamera(std::string("aravis:") + SimcamProcess::kAddress);
  drivers::CameraConfig config = camera->config();
  config.exposure_us = rig.camera.exposure_us;
  config.gain = 0;
  camera->configure(config);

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

}  // namespace
}  // namespace gridscan::acquisition
