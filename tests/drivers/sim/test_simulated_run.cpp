// The simulated projector's projector-run mode on the in-process rig: run() lights patterns 0..N-1
// once, in order, each pulsing the trigger line at its own period boundary of an absolute schedule,
// then goes dark; stop() aborts a run and goes dark; the emulated wire can drop a pulse.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <thread>

#include "drivers/sim/simulated_projector.h"
#include "sim/scaled_sensor.h"
#include "sim/scene/named_scenes.h"
#include "sim/virtual_rig/virtual_rig.h"

namespace gridscan::drivers {
namespace {

using std::chrono::microseconds;
using std::chrono::steady_clock;

// A started projector with the default sequence loaded, on a small rig.
class SimulatedRun : public ::testing::Test {
 protected:
  void SetUp() override {
    projector_.load(sequence_);
    projector_.start();
  }
  static constexpr microseconds kPeriod{5000};
  sim::VirtualRig rig_{sim::withSensor(sim::RigSpec{}, 64, 48), sim::namedScene("sphere-on-plane")};
  SimulatedProjector projector_{"sim", rig_};
  const PatternSequence sequence_;
};

TEST_F(SimulatedRun, DeclaresBothModes) {
  EXPECT_TRUE(projector_.modes().host_stepped);
  EXPECT_TRUE(projector_.modes().projector_run);
}

TEST_F(SimulatedRun, EachPatternPulsesOnceInOrderAtItsBoundaryThenItGoesDark) {
  const std::uint64_t before = rig_.lastPulse();
  const auto called = steady_clock::now();
  projector_.run({kPeriod, kPeriod});
  std::optional<steady_clock::time_point> t0;
  for (int k = 0; k < sequence_.count(); ++k) {
    const auto pulse =
        rig_.waitForPulse(before + std::uint64_t(k), steady_clock::now() + std::chrono::seconds(2));
    ASSERT_TRUE(pulse) << "pattern " << k;
    EXPECT_EQ(pulse->number, before + std::uint64_t(k) + 1) << "no pulse lost";
    EXPECT_EQ(pulse->showing.pattern, k);
    if (!t0) t0 = pulse->time;
    EXPECT_GE(*t0, called);
    EXPECT_EQ(pulse->time - *t0, k * kPeriod) << "an absolute schedule: pattern " << k;
  }
  // The run ends dark after the last period, with no more pulses.
  const auto end = *t0 + sequence_.count() * kPeriod;
  while (rig_.showing().pattern && steady_clock::now() < end + std::chrono::seconds(2))
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(rig_.showing().pattern, std::nullopt);
  EXPECT_GE(steady_clock::now(), end);
  EXPECT_EQ(rig_.lastPulse(), before + std::uint64_t(sequence_.count()));
}

TEST_F(SimulatedRun, StopAbortsARunAndGoesDark) {
  const std::uint64_t before = rig_.lastPulse();
  projector_.run({microseconds(100000), microseconds(100000)});  // 1.2 s if it ran out
  ASSERT_TRUE(rig_.waitForPulse(before, steady_clock::now() + std::chrono::seconds(2)));
  projector_.stop();
  EXPECT_EQ(rig_.showing().pattern, std::nullopt);
  const std::uint64_t after_stop = rig_.lastPulse();
  EXPECT_FALSE(rig_.waitForPulse(after_stop, steady_clock::now() + std::chrono::milliseconds(250)))
      << "no pulse after stop()";
}

TEST_F(SimulatedRun, ADroppedPulseFiresButNoCameraSeesIt) {
  rig_.dropPulses({rig_.firedPulses() + 3});
  const std::uint64_t before = rig_.lastPulse();
  projector_.run({kPeriod, kPeriod});
  std::optional<int> previous;
  for (int seen = 0; seen < sequence_.count() - 1; ++seen) {
    const auto pulse = rig_.waitForPulse(before + std::uint64_t(seen),
                                         steady_clock::now() + std::chrono::seconds(2));
    ASSERT_TRUE(pulse);
    EXPECT_EQ(pulse->showing.pattern, seen < 2 ? seen : seen + 1) << "pattern 2's pulse is lost";
    previous = pulse->showing.pattern;
  }
  EXPECT_EQ(previous, sequence_.count() - 1);
  projector_.stop();
  EXPECT_EQ(rig_.firedPulses() - rig_.lastPulse(), 1u);
}

}  // namespace
}  // namespace gridscan::drivers
