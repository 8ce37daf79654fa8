// The factory: a URI picks one of the backends the program was built with, and a URI naming
// another says which it has. This test program is built with no backend but the one it registers
// itself, which makes nothing.
#include <gtest/gtest.h>

#include "drivers/backend_registration.h"
#include "drivers/factory.h"
#include "pipeline/core/error.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers {
namespace {

using gridscan::testing::errorOf;

std::string lastArgument;

std::unique_ptr<Camera> makeNothing(std::string_view argument, const DeviceContext&) {
  lastArgument = std::string(argument);
  throw Error("camera 'test:" + lastArgument + "': the test backend makes no device");
}

const CameraRegistration kTestBackend{"test", makeNothing};

TEST(Factory, ListsTheBackendsThisProgramHas) {
  EXPECT_EQ(cameraBackends(), std::vector<std::string>{"test"});
  EXPECT_TRUE(projectorBackends().empty());
}

TEST(Factory, PassesWhatFollowsTheColonToTheBackend) {
  EXPECT_EQ(errorOf([] { makeCamera("test:a:b"); }),
            "camera 'test:a:b': the test backend makes no device");
  EXPECT_EQ(lastArgument, "a:b");
  EXPECT_EQ(errorOf([] { makeCamera("test"); }),
            "camera 'test:': the test backend makes no device");
  EXPECT_EQ(lastArgument, "");
}

TEST(Factory, ABackendTheProgramLacksIsNamedWithThoseItHas) {
  EXPECT_EQ(errorOf([] { makeCamera("v4l2:/dev/video0"); }),
            "camera 'v4l2:/dev/video0': this program has no backend 'v4l2' (it has: test)");
  EXPECT_EQ(errorOf([] { makeProjector("sim"); }),
            "projector 'sim': this program has no backend 'sim' (it has: none)");
  EXPECT_EQ(errorOf([] { makeCamera(""); }),
            "camera '': this program has no backend '' (it has: test)");
}

}  // namespace
}  // namespace gridscan::drivers
