// The GPIO backend's parts that need no gpiochip: the URI, parsed strictly, and a chip that is not
// there. Against a real gpiochip (gpio-sim in a VM) it is tested in tests/drivers/gpio/vm.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>

#include "drivers/factory.h"
#include "drivers/projector/gpio/gpio_uri.h"
#include "tests/support/error_text.h"
#include "tests/support/open_fds.h"

namespace gridscan::drivers::gpio {
namespace {

using namespace std::chrono_literals;
using gridscan::testing::errorOf;

const std::string kId = "gpio:test";

TEST(GpioUri, ALineByChipAndOffsetOrByName) {
  const GpioUri a = parseGpioUri("gpiochip0:3", kId);
  EXPECT_EQ(a.output.chip, "gpiochip0");
  EXPECT_EQ(a.output.offset, 3u);
  EXPECT_FALSE(a.output.active_low);
  EXPECT_FALSE(a.input);
  EXPECT_EQ(a.width, 100us);
  EXPECT_EQ(a.period, 10ms);

  const GpioUri b = parseGpioUri("/dev/gpiochip1:12", kId);
  EXPECT_EQ(b.output.chip, "/dev/gpiochip1");
  EXPECT_EQ(b.output.offset, 12u);

  const GpioUri c = parseGpioUri("PROJ_TRIG", kId);
  EXPECT_TRUE(c.output.chip.empty());
  EXPECT_EQ(c.output.name, "PROJ_TRIG");
}

TEST(GpioUri, EveryOption) {
  const GpioUri u = parseGpioUri(
      "gpiochip0:3?active-low&width=250us&period=2ms&input=gpiochip1:4&input-active-low", kId);
  EXPECT_TRUE(u.output.active_low);
  EXPECT_EQ(u.width, 250us);
  EXPECT_EQ(u.period, 2ms);
  ASSERT_TRUE(u.input);
  EXPECT_EQ(u.input->chip, "gpiochip1");
  EXPECT_EQ(u.input->offset, 4u);
  EXPECT_TRUE(u.input->active_low);
  EXPECT_EQ(parseGpioUri("x?width=5000ns&period=1s", kId).width, 5us);
  EXPECT_EQ(parseGpioUri("x?input=TRIG_OUT", kId).input->name, "TRIG_OUT");
  EXPECT_FALSE(parseGpioUri("x?input=TRIG_OUT", kId).input->active_low);
}

TEST(GpioUri, BadInputIsNamed) {
  const auto error = [](const char* argument) {
    return errorOf([&] { parseGpioUri(argument, kId); });
  };
  EXPECT_CONTAINS(error(""), "gpio:test: no trigger line");
  EXPECT_CONTAINS(error("?width=1ms"), "no trigger line");
  EXPECT_CONTAINS(error("gpiochip0:x"), "trigger line 'gpiochip0:x' is neither");
  EXPECT_CONTAINS(error("gpiochip0:"), "is neither");
  EXPECT_CONTAINS(error(":3"), "is neither");
  EXPECT_CONTAINS(error("gpiochip0:-1"), "is neither");
  EXPECT_CONTAINS(error("gpiochip0:3?speed=1"), "unknown option 'speed=1'");
  EXPECT_CONTAINS(error("gpiochip0:3?"), "unknown option ''");
  EXPECT_CONTAINS(error("gpiochip0:3?active-low=1"), "option 'active-low' takes no value");
  EXPECT_CONTAINS(error("gpiochip0:3?width"), "option 'width' needs =");
  EXPECT_CONTAINS(error("gpiochip0:3?width=1ms&width=2ms"), "option 'width' is given twice");
  EXPECT_CONTAINS(error("gpiochip0:3?width=100"), "width='100' is not a positive duration");
  EXPECT_CONTAINS(error("gpiochip0:3?width=1.5ms"), "width='1.5ms' is not");
  EXPECT_CONTAINS(error("gpiochip0:3?width=0us"), "width='0us' is not");
  EXPECT_CONTAINS(error("gpiochip0:3?period=-1ms"), "period='-1ms' is not");
  EXPECT_CONTAINS(error("gpiochip0:3?period=99999999999s"), "is not a positive duration");
  EXPECT_CONTAINS(error("gpiochip0:3?input="), "no input line");
  EXPECT_CONTAINS(error("gpiochip0:3?input=chip:y"), "input line 'chip:y' is neither");
  EXPECT_CONTAINS(error("gpiochip0:3?input-active-low"), "input-active-low without input=");
  EXPECT_CONTAINS(error("gpiochip0:3?width=10ms"),
                  "gpio:test: width 10ms is not shorter than period 10ms");
  EXPECT_CONTAINS(error("gpiochip0:3?width=2ms&period=1500us"),
                  "width 2ms is not shorter than period 1500us");
}

TEST(GpioProjector, AChipThatIsNotThereIsNamedAndLeavesNothingOpen) {
  const int fds = gridscan::testing::openFdCount();
  EXPECT_EQ(errorOf([] { makeProjector("gpio:no-such-gpiochip:3"); }),
            "gpio:no-such-gpiochip:3: GPIO chip 'no-such-gpiochip' does not open (No such file "
            "or directory)");
  EXPECT_CONTAINS(errorOf([] { makeProjector("gpio:no-such-gpio-line-name?width=1ms"); }),
                  "gpio:no-such-gpio-line-name?width=1ms: no GPIO chip has a line named "
                  "'no-such-gpio-line-name'");
  EXPECT_EQ(gridscan::testing::openFdCount(), fds);
}

TEST(GpioProjector, TheFactoryHasTheBackend) {
  const auto names = projectorBackends();
  EXPECT_NE(std::find(names.begin(), names.end(), "gpio"), names.end());
}

}  // namespace
}  // namespace gridscan::drivers::gpio
