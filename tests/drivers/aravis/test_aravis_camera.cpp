// The Aravis backend on its own: a device that does not answer is named, URI options are parsed
// strictly, and GigE Vision's wrapping frame ids are counted right. Against a real GigE Vision
// device on loopback, gridscan-simcam, it is tested in tests/tools/simcam.
#include <gtest/gtest.h>

#include <algorithm>

#include "drivers/camera/aravis/frame_numbering.h"
#include "drivers/factory.h"
#include "tests/support/error_text.h"
#include "tests/support/open_fds.h"

namespace gridscan::drivers {
namespace {

using gridscan::testing::errorOf;
using gridscan::testing::openFdCount;

TEST(AravisCamera, IsBuiltIn) {
  const std::vector<std::string> backends = cameraBackends();
  EXPECT_NE(std::find(backends.begin(), backends.end(), "aravis"), backends.end());
}

TEST(AravisCamera, ADeviceThatIsNotThereIsNamedAndLeavesNoDescriptorOpen) {
  // Aravis's first use opens what it keeps for the process (glib's main context); a camera's own
  // sockets are what must not outlive it.
  errorOf([] { makeCamera("aravis:gridscan-nosuch-camera"); });
  const int before = openFdCount();
  const std::string error = errorOf([] { makeCamera("aravis:gridscan-nosuch-camera"); });
  EXPECT_EQ(error.rfind("aravis:gridscan-nosuch-camera: cannot open the device", 0), 0u) << error;
  EXPECT_EQ(openFdCount(), before);
}

TEST(AravisCamera, UriOptionsAreParsedStrictly) {
  const auto error = [](const std::string& uri) { return errorOf([&] { makeCamera(uri); }); };
  EXPECT_EQ(error("aravis:127.0.0.1?packet-sise=1500"),
            "aravis:127.0.0.1?packet-sise=1500: option packet-sise: unknown (options are "
            "packet-size, socket-buffer, packet-resend)");
  EXPECT_EQ(error("aravis:127.0.0.1?packet-size=15x0"),
            "aravis:127.0.0.1?packet-size=15x0: option packet-size: '15x0' is not a whole number "
            "of bytes in 576 .. 65518");
  EXPECT_EQ(error("aravis:127.0.0.1?packet-size=100"),
            "aravis:127.0.0.1?packet-size=100: option packet-size: '100' is not a whole number of "
            "bytes in 576 .. 65518");
  EXPECT_EQ(error("aravis:127.0.0.1?socket-buffer=1048576"),
            "aravis:127.0.0.1?socket-buffer=1048576: option socket-buffer: '1048576' is not auto "
            "or fixed:<bytes>");
  EXPECT_EQ(error("aravis:127.0.0.1?socket-buffer=fixed:"),
            "aravis:127.0.0.1?socket-buffer=fixed:: option socket-buffer: '' is not a whole number "
            "of bytes in 4096 .. 1073741824");
  EXPECT_EQ(error("aravis:127.0.0.1?packet-resend=sometimes"),
            "aravis:127.0.0.1?packet-resend=sometimes: option packet-resend: 'sometimes' is not "
            "always or never");
  EXPECT_EQ(error("aravis:127.0.0.1?packet-size=1500&packet-size=9000"),
            "aravis:127.0.0.1?packet-size=1500&packet-size=9000: option packet-size is given "
            "twice");
  EXPECT_EQ(error("aravis:127.0.0.1?packet-size"),
            "aravis:127.0.0.1?packet-size: option 'packet-size' is not <name>=<value>");
  EXPECT_EQ(error("aravis:127.0.0.1?"), "aravis:127.0.0.1?: option '' is not <name>=<value>");
}

TEST(AravisCamera, FrameIdGapsCountAcrossTheSixteenBitWrap) {
  using aravis::framesMissedBetween;
  EXPECT_EQ(framesMissedBetween(1, 2), 0u);
  EXPECT_EQ(framesMissedBetween(1, 5), 3u);
  EXPECT_EQ(framesMissedBetween(65535, 1), 0u) << "65535 is followed by 1: 0 is skipped";
  EXPECT_EQ(framesMissedBetween(65534, 2), 2u) << "65535 and 1 missed";
  EXPECT_EQ(framesMissedBetween(7, 7), 0u) << "a repeat is no gap";
  EXPECT_EQ(framesMissedBetween(500, 1), 0u) << "a restarted device is no gap";
  EXPECT_EQ(framesMissedBetween(70000, 70004), 3u) << "extended (64-bit) ids do not wrap";
}

}  // namespace
}  // namespace gridscan::drivers
