// ThreadGovernor (sim/thread_governor.hpp) on a synthetic machine: each step does 1000
// particle-steps and takes a wall time that depends on the thread count and on whether another
// process shares the cores. The bounds follow from the design: exploring windows of 0.5 s at
// the other count after 15, 30, 60 and then every 120 s are at most 0.5 / 15.5 = 3.2 % of the
// time, and the first window of a run (0.5 s at the full count) 0.4 % of 120 s; a change of
// conditions is seen within two windows (1 s).
#include <gtest/gtest.h>

#include "rubble/sim/thread_governor.hpp"

namespace rubble {
namespace {

struct Outcome {
  double time_at_full = 0, time_at_one = 0, work = 0, wall = 0;
  double last_switch_to_one = -1; // first time after `from` that it ran at one thread
};

/// Runs the governor for `until` seconds of wall time; `step_s(threads, now)` is a step's wall
/// time. Counts the time spent at each count from `from` on.
template <class StepTime> Outcome drive(ThreadGovernor& g, StepTime step_s, double until, double from = 0) {
  Outcome o;
  double now = 0;
  int t = g.after_step(0, now);
  while (now < until) {
    const double dt = step_s(t, now);
    now += dt;
    if (now >= from) {
      (t == g.max_threads() ? o.time_at_full : o.time_at_one) += dt;
      o.work += 1000;
      o.wall += dt;
      if (t == 1 && o.last_switch_to_one < 0) o.last_switch_to_one = now;
    }
    t = g.after_step(1000, now);
  }
  return o;
}

TEST(ThreadGovernor, KeepsAllThreadsOnAQuietMachine) {
  ThreadGovernor g(2);
  const auto o = drive(g, [](int t, double) { return t == 2 ? 0.5e-3 : 0.9e-3; }, 120);
  EXPECT_GT(o.time_at_full / o.wall, 1 - 0.04);
  EXPECT_GT(o.work / o.wall, 0.96 * 1000 / 0.5e-3); // within the exploring cost of fixed 2 threads
  EXPECT_NEAR(g.rate_full(), 1000 / 0.5e-3, 1e-6 * 1000 / 0.5e-3);
  EXPECT_NEAR(g.rate_one(), 1000 / 0.9e-3, 1e-6 * 1000 / 0.9e-3);
}

TEST(ThreadGovernor, FallsBackToOneThreadWhenTheCoresAreShared) {
  // 2 threads beside two busy processes: 3.5e6 against 5e6 particle-steps/s at 1 (measured
  // on bed_10k: 3.5e6 and 4.4-5.8e6)
  ThreadGovernor g(2);
  const auto o = drive(g, [](int t, double) { return t == 2 ? 1000 / 3.5e6 : 1000 / 5e6; }, 120);
  EXPECT_GT(o.time_at_one / o.wall, 1 - 0.045);
  EXPECT_GT(o.work / o.wall, 0.97 * 5e6); // never slower than --threads 1, less the exploring
}

TEST(ThreadGovernor, NoticesContentionThatStartsMidRun) {
  // quiet for 30 s, then shared: within two windows of its start it runs at one thread
  ThreadGovernor g(2);
  auto step = [](int t, double now) {
    const bool shared = now >= 30;
    return t == 2 ? (shared ? 1000 / 2.0e6 : 1000 / 1.2e7) : (shared ? 1000 / 5e6 : 1000 / 6e6);
  };
  const auto o = drive(g, step, 60, 30);
  ASSERT_GT(o.last_switch_to_one, 0);
  EXPECT_LT(o.last_switch_to_one - 30, 1.0 + 1e-3);
  EXPECT_GT(o.time_at_one / o.wall, 0.9);
}

TEST(ThreadGovernor, LooksLessOftenWhileItsChoiceStands) {
  // shared throughout: explorations after 15, 30, 60, 120, 120 ... s; in 600 s about 7 windows
  // of 0.5 s at two threads besides the first, against 38 at a fixed 15 s
  ThreadGovernor g(2);
  const auto o = drive(g, [](int t, double) { return t == 2 ? 1000 / 3.5e6 : 1000 / 5e6; }, 600);
  EXPECT_LT(o.time_at_full, 0.5 * 9 + 0.01);
  EXPECT_GT(o.time_at_full, 0.5 * 5);
}

TEST(ThreadGovernor, OneThreadIsNotGoverned) {
  ThreadGovernor g(1);
  const auto o = drive(g, [](int, double) { return 1e-3; }, 20);
  EXPECT_EQ(g.threads(), 1);
  EXPECT_EQ(g.decisions(), 0);
  EXPECT_DOUBLE_EQ(o.time_at_full, o.wall); // its full count is 1
}

} // namespace
} // namespace rubble
