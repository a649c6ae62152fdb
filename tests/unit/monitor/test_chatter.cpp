// The local chatter check: a command alternating tick to tick (what a sampled-unstable velocity
// feedback produces first) is flagged within persist windows; smooth commands, ramps, single
// steps and a resting arm never are; the supervisor leaves run on it; it allocates nothing.
#include <gtest/gtest.h>

#include <cmath>

#include "teleop/monitor/chatter_check.hpp"
#include "teleop/monitor/node_monitor.hpp"
#include "teleop/monitor/supervisor.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop::monitor;
using teleop::model::MatQ;
using teleop::model::VecQ;
using teleop::model::VecX;

namespace {
// A 10 N m command at 0.5 Hz on 3 joints, plus an alternation of `amp` from tick `from` on.
VecQ command(int k, double amp, int from) {
  const double t = k * 1e-3;
  VecQ tau(3);
  tau << 10.0 * std::sin(M_PI * t), 5.0 + 2.0 * std::cos(M_PI * t), 0.5 * t;
  if (k >= from) tau.array() += amp * ((k % 2) ? 1.0 : -1.0);
  return tau;
}
}  // namespace

TEST(ChatterCheck, SmoothRampsAndStepsAreNotChatter) {
  ChatterCheck c(ChatterConfig{});
  for (int k = 0; k < 20000; ++k) {
    VecQ tau = command(k, 0.0, 0);
    if (k >= 7000) tau[0] += 3.0;   // a step (contact, a phase change): one second difference
    if (k % 7 == 3) tau[1] += 0.5;  // isolated one-tick blips at no fixed parity (lost samples)
    EXPECT_FALSE(c.push(tau)) << k;
  }
  EXPECT_EQ(c.counters().windows, 399u);  // (20000 - 2) / 50: every tick after the first two
  EXPECT_EQ(c.counters().flagged, 0u);
  EXPECT_EQ(c.counters().episodes, 0u);
  EXPECT_LT(c.counters().worst_ratio, 0.01);
  // A resting arm: a constant command, and rounding-level noise below the floor.
  ChatterCheck rest(ChatterConfig{});
  for (int k = 0; k < 5000; ++k) EXPECT_FALSE(rest.push(VecQ::Constant(3, 1e-3) * (1.0 + ((k % 2) ? 1e-7 : 0.0))));
  EXPECT_EQ(rest.counters().episodes, 0u);
}

TEST(ChatterCheck, AlternationIsFlaggedWithinPersistWindowsAndClearsAfter) {
  ChatterConfig cfg;
  ChatterCheck c(cfg);
  int first = -1, cleared = -1;
  for (int k = 0; k < 8000; ++k) {
    // 1.5 N m alternation per joint (25-45 % of the command) from 3 s to 5 s.
    const bool on = c.push(command(k, k < 5000 ? 1.5 : 0.0, 3000));
    if (on && first < 0) first = k;
    if (first >= 0 && !on && cleared < 0) cleared = k;
  }
  ASSERT_GE(first, 3000);
  EXPECT_LE(first, 3000 + static_cast<int>((cfg.persist + 1) * cfg.window));
  ASSERT_GE(cleared, 5000);
  EXPECT_LE(cleared, 5000 + static_cast<int>(2 * cfg.window));
  EXPECT_EQ(c.counters().episodes, 1u);
  EXPECT_GT(c.counters().worst_ratio, cfg.ratio);
  // An alternation of 0.1 N m per joint (below 6 % of the command) is below the ratio: not chatter.
  ChatterCheck small(cfg);
  for (int k = 0; k < 8000; ++k) (void)small.push(command(k, 0.1, 3000));
  EXPECT_EQ(small.counters().episodes, 0u);
}

TEST(ChatterCheck, DisabledChecksNothing) {
  ChatterConfig cfg;
  cfg.enabled = false;
  ChatterCheck c(cfg);
  for (int k = 0; k < 1000; ++k) EXPECT_FALSE(c.push(command(k, 5.0, 0)));
  EXPECT_EQ(c.counters().windows, 0u);
}

TEST(ChatterCheck, NodeMonitorRaisesItToTheSupervisorWithoutAllocating) {
  NodeMonitorConfig nc;
  nc.side = Side::kFollower;
  nc.params.lambda = 1.0;
  nc.params.tbar_s = 0.1;
  nc.params.tbar_r = 0.1;
  NodeMonitor node(nc);
  SupervisorConfig sc;
  Supervisor sup(sc);
  VecQ s = VecQ::Constant(3, 0.01);
  MatQ m = MatQ::Identity(3, 3);
  VecX x = VecX::Constant(3, 0.2), z = VecX::Zero(3);
  double left_run = -1.0;
  {
    teleop::testing::AllocationScope scope;
    for (int k = 0; k < 6000; ++k) {
      const double t = k * 1e-3;
      const VecQ tau = command(k, 1.0, 4000);
      (void)node.local_step(t, x, SideSignals{s, m, m, z, z, x, x, z, 0.0, &tau});
      const auto& out = sup.step(t, 1e-3, node.supervisor_inputs(true, true));
      if (out.mode == Mode::kDegraded && left_run < 0) left_run = t;
    }
    EXPECT_EQ(scope.count(), 0u);
  }
  ASSERT_GT(left_run, 4.0);
  EXPECT_LT(left_run, 4.2);
  EXPECT_EQ(sup.log(sup.log_size() - 1).cause, Cause::kChatter);
  EXPECT_TRUE(node.report().violation_flags & kBitChatter);
  const MonitorSummary sm = node.summary();
  EXPECT_EQ(sm.chatter_episodes, 1u);
  EXPECT_GT(sm.chatter_windows, 100u);
  EXPECT_EQ(to_string(Cause::kChatter), "chatter");
}
