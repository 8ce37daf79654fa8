// The DLPC350 URI, parsed strictly. Against a USB device (a gadget in a VM) the backend is tested
// in tests/drivers/dlpc350/vm.
#include <gtest/gtest.h>

#include <chrono>

#include "drivers/projector/dlpc350/dlpc350_uri.h"
#include "tests/support/error_text.h"

namespace gridscan::drivers::dlpc350 {
namespace {

using namespace std::chrono_literals;
using gridscan::testing::errorOf;

const std::string kId = "dlpc350:test";

TEST(Dlpc350Uri, EmptyIsTheFirstDeviceWithDefaults) {
  const Dlpc350Uri uri = parseDlpc350Uri("", kId);
  EXPECT_TRUE(uri.ports.empty());
  EXPECT_EQ(locationText(uri), "");
  EXPECT_EQ(uri.first_image, 0);
  EXPECT_EQ(uri.leds, Leds::kWhite);
  EXPECT_EQ(uri.timeout, 2000ms);
}

TEST(Dlpc350Uri, ALocationAndEveryOption) {
  const Dlpc350Uri uri = parseDlpc350Uri("3-2.4?image=6&leds=blue&timeout=250", kId);
  EXPECT_EQ(uri.bus, 3);
  EXPECT_EQ(uri.ports, (std::vector<std::uint8_t>{2, 4}));
  EXPECT_EQ(locationText(uri), "3-2.4");
  EXPECT_EQ(uri.first_image, 6);
  EXPECT_EQ(uri.leds, Leds::kBlue);
  EXPECT_EQ(uri.timeout, 250ms);
  EXPECT_EQ(parseDlpc350Uri("?leds=red", kId).leds, Leds::kRed);
}

TEST(Dlpc350Uri, BadInputIsNamed) {
  const std::string location =
      " is not <bus>-<port>[.<port>...] (numbers, as in /sys/bus/usb/devices: 1-1, 3-2.4)";
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("1", kId); }), kId + ": location '1'" + location);
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("1-", kId); }), kId + ": location '1-'" + location);
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("1-2.x", kId); }), kId + ": location '1-2.x'" + location);
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("0-1", kId); }), kId + ": location '0-1'" + location);
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("?speed=1", kId); }),
            kId + ": unknown option 'speed=1' (options: image=, leds=, timeout=)");
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("?image", kId); }),
            kId + ": option 'image' needs a value (image=...)");
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("?image=1&image=2", kId); }),
            kId + ": option 'image' is given twice");
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("?image=256", kId); }),
            kId + ": image='256' is not a flash image index (0..255)");
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("?timeout=0", kId); }),
            kId + ": timeout='0' is not a number of milliseconds (1..600000)");
  EXPECT_EQ(errorOf([] { parseDlpc350Uri("?leds=pink", kId); }),
            kId + ": leds='pink' is not one of red, green, yellow, blue, magenta, cyan, white");
}

}  // namespace
}  // namespace gridscan::drivers::dlpc350
