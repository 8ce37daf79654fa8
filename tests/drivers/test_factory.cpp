// The factory: URIs pick a backend, and a bad URI says what is wrong with it.
#include <gtest/gtest.h>

#include "drivers/factory.h"
#include "drivers/sim/sim_rig_state.h"
#include "pipeline/core/error.h"
#include "sim/scene/named_scenes.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers {
namespace {

using gridscan::testing::errorOf;

TEST(Factory, MakesTheSimulatedPairOnOneRig) {
  SimRigState rig(sim::Rig{}, sim::namedScene("plane"));
  const DeviceContext context{&rig};
  const auto camera = makeCamera("sim", context);
  const auto projector = makeProjector("sim", context);
  EXPECT_EQ(camera->id(), "sim");
  EXPECT_EQ(camera->sensor().width, 1280);
  EXPECT_EQ(projector->id(), "sim");
  EXPECT_EQ(projector->patternCount(), 0);
}

TEST(Factory, ListsItsBackends) {
  EXPECT_EQ(cameraBackends(), (std::vector<std::string>{"sim", "aravis"}));
  EXPECT_EQ(projectorBackends(), (std::vector<std::string>{"sim", "simcam"}));
}

TEST(Factory, BadUrisSayWhatIsWrong) {
  EXPECT_EQ(errorOf([] { makeCamera("v4l3:/dev/video0"); }),
            "camera 'v4l3:/dev/video0': unknown backend 'v4l3' (known: sim, aravis)");
  EXPECT_EQ(errorOf([] { makeCamera("sim"); }),
            "camera 'sim': no simulated rig to image (DeviceContext::sim_rig is not set)");
  EXPECT_EQ(errorOf([] { makeProjector("dlp"); }),
            "projector 'dlp': unknown backend 'dlp' (known: sim, simcam)");
  EXPECT_EQ(errorOf([] { makeProjector("simcam:127.0.0.1:port"); }),
            "projector 'simcam:127.0.0.1:port': 'port' is not a port number");
  EXPECT_EQ(errorOf([] { makeProjector("simcam:localhost"); }),
            "projector 'simcam:localhost': simcam localhost:3957: not an IPv4 address and port");
}

TEST(Factory, AnAravisDeviceThatIsNotThereIsNamed) {
  const std::string error = errorOf([] { makeCamera("aravis:gridscan-nosuch-camera"); });
  EXPECT_EQ(error.rfind("aravis:gridscan-nosuch-camera: cannot open the device", 0), 0u) << error;
}

}  // namespace
}  // namespace gridscan::drivers
