// The GPIO backend's pulses on gpio-sim, inside the VM: their edges seen from the simulator's side
// by sampling the line's sysfs value, against the backend's own CLOCK_MONOTONIC readings around
// each set; the width and period jitter of 1000 pulses (reported, not asserted: the guest's clock
// is QEMU's instruction count, not a board's); the input line's edges driven by pulls from the
// simulator's side; and the projector's trigger out emulated from there, one pulse dropped.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "drivers/projector/gpio/gpio_projector.h"
#include "pipeline/core/error.h"
#include "tests/drivers/gpio/vm/gpio_sim.h"

namespace gridscan::drivers::gpio {
namespace {

namespace sim = gridscan::testing::gpio_sim;
using namespace std::chrono_literals;

// Waits (10 s of the guest's clock at most) until `done` holds; false if it never does.
template <typename F>
bool waitFor(F done) {
  const std::int64_t end = sim::nowNs() + 10'000'000'000;
  while (!done()) {
    if (sim::nowNs() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

double us(std::int64_t ns) {
  return double(ns) / 1000.0;
}

void report(const std::string& what, const std::vector<double>& values) {
  const sim::Spread s = sim::spread(values);
  std::printf("report: gpio %s (us): median %.1f, p99 %.1f, worst %.1f, n %zu\n", what.c_str(),
              s.median, s.p99, s.worst, values.size());
}

TEST(GpioTiming, EdgesSampledOnTheSimSideLieWhereTheBackendSetThem) {
  auto projector = sim::openProjector(sim::uri(0, "?width=2ms&period=5ms"));
  projector->load(PatternSequence());
  const int n = projector->patternCount();
  std::vector<sim::Transition> seen;
  double sample_us = 0;
  {
    sim::Sampler sampler(0);
    projector->start();
    projector->run({2ms, 5ms});
    projector->waitRun();
    ASSERT_TRUE(waitFor([&] { return sampler.transitions().size() >= std::size_t(2 * n); }))
        << "the sim side saw " << sampler.transitions().size() << " edges of " << 2 * n;
    seen = sampler.transitions();
    sample_us = us(sampler.sampledNs()) / double(sampler.samples());
  }
  const std::vector<Pulse> pulses = projector->pulses();
  ASSERT_EQ(pulses.size(), std::size_t(n));
  ASSERT_EQ(seen.size(), std::size_t(2 * n));
  std::vector<double> widths, periods;
  for (int k = 0; k < n; ++k) {
    const Pulse& p = pulses[k];
    const sim::Transition& rise = seen[2 * k];
    const sim::Transition& fall = seen[2 * k + 1];
    EXPECT_TRUE(rise.rising && !fall.rising) << "pulse " << k;
    // The sim side saw each edge after the backend began setting it and the sample before began,
    // and before the sample that saw it ended and the backend's set had returned... or later.
    EXPECT_LE(rise.after_ns, p.rise_after_ns) << "pulse " << k;
    EXPECT_GE(rise.before_ns, p.rise_before_ns) << "pulse " << k;
    EXPECT_LE(fall.after_ns, p.fall_after_ns) << "pulse " << k;
    EXPECT_GE(fall.before_ns, p.fall_before_ns) << "pulse " << k;
    widths.push_back(us(fall.before_ns - rise.before_ns));
    if (k > 0) periods.push_back(us(rise.before_ns - seen[2 * k - 2].before_ns));
  }
  std::printf("report: gpio sim-side sampling: one sysfs read every %.1f us\n", sample_us);
  report("width 2ms seen from the sim side", widths);
  report("period 5ms seen from the sim side", periods);
}

TEST(GpioTiming, TheJitterOf1000Pulses) {
  auto projector = sim::openProjector(sim::uri(7, "?width=100us&period=1ms"));
  PatternSpec spec;
  spec.steps = 50;
  spec.periods = {20, 22};
  spec.width = spec.height = 100;
  const PatternSequence sequence(spec);
  ASSERT_EQ(sequence.count(), 100);
  projector->load(sequence);
  std::vector<double> lateness, width_error, period_error, set_time;
  for (int run = 0; run < 10; ++run) {
    projector->start();
    projector->run({1ms, 1ms});
    projector->waitRun();
    const std::vector<Pulse> pulses = projector->pulses();
    ASSERT_EQ(pulses.size(), 100u);
    for (std::size_t k = 0; k < pulses.size(); ++k) {
      const Pulse& p = pulses[k];
      // Absolute sleeps never end early.
      EXPECT_GE(p.rise_before_ns, p.deadline_ns);
      EXPECT_GE(p.fall_before_ns, p.deadline_ns + 100'000);
      const std::int64_t rise = (p.rise_before_ns + p.rise_after_ns) / 2;
      const std::int64_t fall = (p.fall_before_ns + p.fall_after_ns) / 2;
      lateness.push_back(us(p.rise_before_ns - p.deadline_ns));
      width_error.push_back(std::abs(us(fall - rise) - 100.0));
      set_time.push_back(us(p.rise_after_ns - p.rise_before_ns));
      if (k > 0) {
        const Pulse& q = pulses[k - 1];
        EXPECT_EQ(p.deadline_ns - q.deadline_ns, 1'000'000);
        period_error.push_back(
            std::abs(us(rise - (q.rise_before_ns + q.rise_after_ns) / 2) - 1000));
      }
    }
    projector->stop();
  }
  EXPECT_EQ(lateness.size(), 1000u);
  report("rise lateness after its deadline, 1000 pulses", lateness);
  report("|width - 100us|, 1000 pulses", width_error);
  report("|period - 1ms| within runs, 990 periods", period_error);
  report("one set_value ioctl", set_time);
}

TEST(GpioInput, EdgesPulledOnTheSimSideAreSeenWithTimestamps) {
  sim::pull(6, false);
  for (const bool active_low : {false, true}) {
    auto projector = sim::openProjector(
        sim::uri(0, "?input=" + sim::chipName() + ":6" + (active_low ? "&input-active-low" : "")));
    projector->load(PatternSequence());
    projector->start();
    EXPECT_TRUE(projector->inputEdges().empty());
    std::int64_t before[2], seen[2];
    for (int i = 0; i < 2; ++i) {
      before[i] = sim::nowNs();
      sim::pull(6, i == 0);
      ASSERT_TRUE(waitFor([&] { return projector->inputEdges().size() > std::size_t(i); }))
          << "no edge after pull " << i;
      seen[i] = sim::nowNs();
    }
    const std::vector<Edge> edges = projector->inputEdges();
    ASSERT_EQ(edges.size(), 2u);
    // Pulled up, the line rises; active-low, it falls (logical levels).
    EXPECT_EQ(edges[0].rising, !active_low);
    EXPECT_EQ(edges[1].rising, active_low);
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(edges[i].monotonic_ns, before[i]);
      EXPECT_LE(edges[i].monotonic_ns, seen[i]);
      std::printf("report: gpio input edge %d%s: kernel timestamp %.1f us after the pull began\n",
                  i, active_low ? " (active-low)" : "", us(edges[i].monotonic_ns - before[i]));
    }
    projector->stop();
    projector->start();
    EXPECT_TRUE(projector->inputEdges().empty());
  }
}

// The projector played from the simulator's side: a sampler on the trigger line answers each
// pulse on the input line, as a projector's trigger out would, except pulse `drop` (-1: none).
// Pulses of 10 ms: the sampler shares the guest's one vCPU with the test's other threads, and a
// 2 ms pulse was once missed by it (a scheduler time slice), which is the sampler's miss, not the
// backend's.
std::vector<int> unansweredWith(int drop) {
  auto projector =
      sim::openProjector(sim::uri(0, "?width=10ms&period=20ms&input=" + sim::chipName() + ":6"));
  sim::pull(6, false);
  projector->load(PatternSequence());
  const int n = projector->patternCount();
  int rises = 0;
  bool answering = false;
  {
    sim::Sampler projector_side(0, [&](const sim::Transition& t) {
      if (t.rising) answering = rises++ != drop;
      if (answering) sim::pull(6, t.rising);
    });
    projector->start();
    projector->run({10ms, 20ms});
    projector->waitRun();
    const int answered = drop < 0 ? n : n - 1;
    EXPECT_TRUE(waitFor([&] {
      return projector->inputEdges().size() >= std::size_t(2 * answered);
    })) << projector->inputEdges().size()
        << " input edges";
  }
  EXPECT_EQ(projector->pulses().size(), std::size_t(n));
  EXPECT_EQ(rises, n);
  return projector->unansweredPulses();
}

TEST(GpioInput, AMissedPulseIsDetected) {
  EXPECT_EQ(unansweredWith(-1), std::vector<int>{});
  EXPECT_EQ(unansweredWith(4), std::vector<int>{4});
  auto without_input = sim::openProjector(sim::uri(0));
  EXPECT_THROW(without_input->unansweredPulses(), Error);
}

}  // namespace
}  // namespace gridscan::drivers::gpio
