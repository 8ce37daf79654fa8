// The simulated turntable and the simulation maker: the stage turns the scene the simulated
// projector lights (a frame after a move shows the new view), its positions are the scene's views
// around a full turn, its pose guess is the view's camera pose, and what it cannot do is an error
// naming it.
#include <gtest/gtest.h>

#include <memory>

#include "drivers/factory.h"
#include "drivers/sim/simulated_projector.h"
#include "drivers/simulation.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/virtual_rig.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers {
namespace {

using gridscan::testing::errorOf;

TEST(SimulatedStage, TurnsTheSceneTheProjectorLightsOneViewPerPosition) {
  const Simulation simulation =
      makeSimulation({.scene = "part", .sensor_width = 64, .sensor_height = 48});
  ASSERT_EQ(simulation.views.size(), 8u);
  EXPECT_EQ(simulation.model.camera->intrinsics().width, 64);
  DeviceContext context{simulation.rig.get()};
  const auto projector = makeProjector("sim", context);
  context.projector = projector.get();
  const auto stage = makeStage("sim", context);
  EXPECT_EQ(stage->id(), "sim");
  const sim::Scene part = sim::namedScene("part");
  for (int k : {0, 3, 7, 2}) {
    stage->moveTo(45.0 * k);
    EXPECT_EQ(stage->position(), 45.0 * k);
    EXPECT_EQ(simulation.rig->showing().view, k) << "the rig now shows view " << k;
    ASSERT_TRUE(stage->poseGuess());
    EXPECT_TRUE(stage->poseGuess()->matrix().isApprox(part.view(k).matrix()));
  }
  stage->moveTo(-45);  // modulo a turn
  EXPECT_EQ(stage->position(), 315);
  EXPECT_EQ(simulation.rig->showing().view, 7);
  EXPECT_EQ(errorOf([&] { stage->moveTo(100); }),
            "sim: 100 degrees is not one of the scene's 8 turntable positions (every 45 degrees)");
  EXPECT_EQ(stage->position(), 315) << "a refused move leaves the stage where it was";
  EXPECT_EQ(errorOf([&] { stage->moveTo(NAN); }), "sim: cannot move to nan degrees");
}

TEST(SimulatedStage, NeedsTheSimulatedProjectorAndTheSimulationAScene) {
  const Simulation simulation = makeSimulation({.scene = "plane"});
  DeviceContext context{simulation.rig.get()};
  EXPECT_EQ(errorOf([&] { makeStage("sim", context); }),
            "stage 'sim': it turns the simulated scene, so the projector must be 'sim' or "
            "'simcam:<address>', and the views' poses come from the virtual rig "
            "(DeviceContext::projector and virtual_rig)");
  EXPECT_EQ(errorOf([&] { makeStage("sim:fast", context); }),
            "stage 'sim:fast': the simulated stage takes no argument");
  EXPECT_CONTAINS(errorOf([&] { makeStage("lathe", context); }),
                  "stage 'lathe': this program has no backend 'lathe' (it has: sim)");
  EXPECT_CONTAINS(errorOf([] { makeSimulation({.scene = "castle"}); }), "simulation 'castle': ");
}

}  // namespace
}  // namespace gridscan::drivers
