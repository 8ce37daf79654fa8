// The GPIO backend on gpio-sim, inside the VM: line states read back from the simulator's side,
// active-low, a line by name, the order host stepping needs, bad input and a line another process
// holds, each named, with no file descriptor left open.
#include <gpiod.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <future>
#include <string>

#include "drivers/factory.h"
#include "drivers/projector/gpio/gpio_projector.h"
#include "tests/drivers/gpio/vm/gpio_sim.h"
#include "tests/support/error_text.h"
#include "tests/support/open_fds.h"

namespace gridscan::drivers::gpio {
namespace {

namespace sim = gridscan::testing::gpio_sim;
using gridscan::testing::errorOf;
using gridscan::testing::openFdCount;

// The sim values of `offset` sampled while show(k) pulses: whether any sample saw `level`.
bool seenDuringShow(GpioProjector& projector, int k, unsigned offset, int level) {
  auto show = std::async(std::launch::async, [&] { projector.show(k); });
  bool seen = false;
  while (show.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    seen = seen || sim::value(offset) == level;
  show.get();
  return seen;
}

TEST(GpioLines, APulseIsSeenOnTheSimSideAndTheLineIdlesInactive) {
  EXPECT_EQ(sim::value(0), 0);  // gpio-sim's default pull, before anyone drives it
  auto projector = sim::openProjector(sim::uri(0, "?width=200ms&period=300ms"));
  projector->load(PatternSequence());
  projector->start();
  EXPECT_EQ(sim::value(0), 0);
  EXPECT_TRUE(seenDuringShow(*projector, 0, 0, 1));
  EXPECT_EQ(sim::value(0), 0);
  EXPECT_TRUE(seenDuringShow(*projector, 1, 0, 1));
  EXPECT_EQ(sim::value(0), 0);
  ASSERT_EQ(projector->pulses().size(), 2u);
  projector->stop();
  EXPECT_EQ(sim::value(0), 0);
}

TEST(GpioLines, ActiveLowIdlesHighAndPulsesLow) {
  auto projector = sim::openProjector(sim::uri(1, "?active-low&width=200ms&period=300ms"));
  EXPECT_EQ(sim::value(1), 1);  // idle, inactive: high
  projector->load(PatternSequence());
  projector->start();
  EXPECT_TRUE(seenDuringShow(*projector, 0, 1, 0));
  EXPECT_EQ(sim::value(1), 1);
  projector.reset();
}

TEST(GpioLines, ALineByItsName) {
  auto projector =
      sim::openProjector(std::string("gpio:") + sim::kLineName + "?width=200ms&period=300ms");
  EXPECT_EQ(projector->outputLine(), std::string(sim::kLineName) + " (" + sim::chipName() + ":" +
                                         std::to_string(sim::kNamedLine) + ")");
  projector->load(PatternSequence());
  projector->start();
  EXPECT_TRUE(seenDuringShow(*projector, 0, sim::kNamedLine, 1));
}

TEST(GpioLines, HostSteppingGoesInOrderAndSaysWhatTheDeviceWouldShow) {
  auto projector = sim::openProjector(sim::uri(2, "?width=10us&period=20us"));
  const PatternSequence sequence;
  const int n = sequence.count();
  projector->load(sequence);
  projector->start();
  EXPECT_EQ(errorOf([&] { projector->show(1); }),
            projector->id() +
                ": pattern 1 out of order: the projector steps one pattern per pulse, so the next "
                "pulse shows pattern 0 (show 0, 1, ... in order after load())");
  for (int k = 0; k < n; ++k) projector->show(k);
  projector->show(n - 1);  // already shown: no pulse
  EXPECT_EQ(projector->pulses().size(), std::size_t(n));
  // The device went round: it shows 0 next.
  EXPECT_CONTAINS(errorOf([&] { projector->show(3); }), "the next pulse shows pattern 0");
  projector->show(0);
  projector->show(1);
  // Stopped mid-sequence the device stays where it is; a run needs it at 0.
  projector->stop();
  projector->start();
  EXPECT_CONTAINS(errorOf([&] { projector->show(0); }), "the next pulse shows pattern 2");
  EXPECT_CONTAINS(errorOf([&] { projector->run({}); }),
                  "run from pattern 2: a run pulses the whole sequence from pattern 0");
  projector->stop();
  projector->load(sequence);  // reloaded: the device is at its start again
  projector->start();
  projector->show(0);
}

TEST(GpioLines, BadLinesAreNamedAndLeaveNothingOpen) {
  const int fds = openFdCount();
  EXPECT_EQ(errorOf([] { makeProjector("gpio:gpiochip7:0"); }),
            "gpio:gpiochip7:0: GPIO chip 'gpiochip7' does not open (No such file or directory)");
  const std::string beyond = sim::uri(sim::kLines);
  EXPECT_CONTAINS(
      errorOf([&] { makeProjector(beyond); }),
      beyond + ": line 8 is beyond chip " + sim::chipName() + ", which has 8 lines (0..7)");
  EXPECT_EQ(errorOf([] { makeProjector("gpio:no-such-line"); }),
            "gpio:no-such-line: no GPIO chip has a line named 'no-such-line'");
  const std::string input_beyond = sim::uri(0, "?input=" + sim::chipName() + ":9");
  EXPECT_CONTAINS(errorOf([&] { makeProjector(input_beyond); }),
                  input_beyond + ": line 9 is beyond chip");
  EXPECT_CONTAINS(errorOf([] { makeProjector(sim::uri(0, "?width=1ms&period=1ms")); }),
                  "width 1ms is not shorter than period 1ms");
  // The trigger line as its own input: the second request is refused, naming gridscan.
  EXPECT_CONTAINS(errorOf([] { makeProjector(sim::uri(0, "?input=" + sim::chipName() + ":0")); }),
                  "it is in use by 'gridscan'");
  EXPECT_EQ(openFdCount(), fds);
}

TEST(GpioLines, ALineAnotherProcessHoldsNamesItsConsumer) {
  int ready[2], release[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(release), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(ready[0]);
    close(release[1]);
    gpiod_chip* chip = gpiod_chip_open_lookup(sim::chipName().c_str());
    gpiod_line* line = chip ? gpiod_chip_get_line(chip, 3) : nullptr;
    const char ok = line && gpiod_line_request_output(line, "other-rig-process", 0) == 0;
    if (write(ready[1], &ok, 1) != 1) _exit(2);
    char byte;
    while (read(release[0], &byte, 1) > 0) {
    }
    _exit(0);
  }
  close(ready[1]);
  close(release[0]);
  char ok = 0;
  ASSERT_EQ(read(ready[0], &ok, 1), 1);
  ASSERT_TRUE(ok) << "the child could not request the line";
  const int fds = openFdCount();
  const std::string uri = sim::uri(3);
  const std::string error = errorOf([&] { makeProjector(uri); });
  EXPECT_EQ(error.rfind(uri + ": line " + sim::chipName() + ":3 (", 0), 0u) << error;
  EXPECT_CONTAINS(error, ") cannot be requested: it is in use by 'other-rig-process'");
  EXPECT_EQ(openFdCount(), fds);
  close(release[1]);
  close(ready[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // Released, the line is ours.
  EXPECT_NO_THROW(makeProjector(uri));
}

TEST(GpioLines, OpeningRunningAndDestroyingLeavesNothingOpen) {
  const int fds = openFdCount();
  {
    auto projector =
        sim::openProjector(sim::uri(4, "?width=50us&period=100us&input=" + sim::chipName() + ":6"));
    projector->load(PatternSequence());
    projector->start();
    projector->run({std::chrono::microseconds(100), std::chrono::microseconds(200)});
    projector->waitRun();
    EXPECT_EQ(projector->pulses().size(), std::size_t(projector->patternCount()));
    projector->stop();
    projector->start();
    projector->run({std::chrono::microseconds(100), std::chrono::microseconds(200)});
    // Destroyed mid-run: the destructor ends the run and the watcher.
  }
  EXPECT_EQ(openFdCount(), fds);
  EXPECT_EQ(sim::value(4), 0);
}

}  // namespace
}  // namespace gridscan::drivers::gpio
