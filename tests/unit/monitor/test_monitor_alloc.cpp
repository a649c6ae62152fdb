#include <gtest/gtest.h>

#include "teleop/monitor/bound_check.hpp"
#include "teleop/monitor/dissipation_check.hpp"
#include "teleop/monitor/lambda_scheduler.hpp"
#include "teleop/monitor/passivity_observer.hpp"
#include "teleop/monitor/precondition_check.hpp"
#include "teleop/monitor/storage_assembler.hpp"
#include "teleop/monitor/storage_terms.hpp"
#include "teleop/monitor/supervisor.hpp"
#include "teleop/monitor/windowed_rate.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop::monitor;
using teleop::model::MatQ;
using teleop::model::VecQ;
using teleop::model::VecX;

TEST(MonitorAllocation, EveryStepFunctionAllocatesNothing) {
  RtsbtParams p;
  p.lambda = 1.4;
  p.tbar_s = 0.4;
  p.tbar_r = 0.3;
  p.xi = 0.01;
  SideStorage side(Side::kFollower, p, 1e-3, 1.0);
  StorageAssembler as(Side::kLeader, 1500);
  DissipationCheck diss(DissipationConfig{});
  BoundCheck bound(BoundConfig{}, p);
  PreconditionCheck pre(p);
  LambdaScheduler lam(LambdaSchedulerConfig{});
  PassivityPort port;
  Supervisor sup(SupervisorConfig{});
  WindowedRate rate(1000);
  VecQ s = VecQ::Constant(8, 0.1);
  MatQ m = MatQ::Identity(8, 8), d = MatQ::Identity(8, 8);
  VecX e = VecX::Constant(3, 0.01), x = VecX::Constant(3, 0.2), f_out(3);
  SupervisorInputs in;
  in.peer_alive = in.peer_synced = true;
  teleop::testing::AllocationScope scope;
  double sink = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    const LocalTerms& lt = side.step(t, SideSignals{s, m, d, e, e, x, x, e, 0.0});
    as.push_local(t, x, lt);
    const auto a = as.assemble(t - 0.4, x, lt);
    sink += diss.push(t, a.value.v2, a.value.zqz, p.xi, a.value.unmodelled).dv;
    sink += bound.push(t, a.value.z_norm).ratio;
    (void)pre.push_delay(Side::kLeader, 0.2, 1e-4);
    sink += pre.gains_ok();
    sink += lam.step(1e-3, 0.7 + 0.1 * (k > 1500)).lambda;
    sink += port.step(1e-3, x, e, 0.0, f_out).alpha;
    rate.push(k % 10 == 0);
    in.late_rate = rate.rate();
    sink += sup.step(t, 1e-3, in).ramp;
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

#include "teleop/monitor/node_monitor.hpp"

TEST(NodeMonitor, StepsAllocateNothingAndFlagNonFiniteAndGainPremise) {
  NodeMonitorConfig c;
  c.side = Side::kLeader;
  c.params.lambda = 1.4;
  c.params.tbar_s = 0.4;
  c.params.tbar_r = 0.3;
  c.sampled_gain_k = VecQ::Constant(3, 1.0);  // an explicit law's K: the per-tick eigen check runs too
  NodeMonitor node(c);
  VecQ s = VecQ::Constant(3, 0.1);
  MatQ m = MatQ::Identity(3, 3);
  VecX x = VecX::Constant(3, 0.2), z = VecX::Zero(3);
  LocalTerms peer;
  {
    teleop::testing::AllocationScope scope;
    for (int k = 0; k < 2000; ++k) {
      const double t = k * 1e-3;
      const VecQ q = VecQ::Constant(3, 0.01 * k);
      (void)node.local_step(t, x, SideSignals{s, m, m, z, z, x, x, z, 0.0, &s, &q});
      node.on_peer_delay(0.41, 1e-4, true);
      if (k > 500) (void)node.on_peer_sample(t - 0.4, x, peer);
    }
    EXPECT_EQ(scope.count(), 0u);
  }
  SupervisorInputs in = node.supervisor_inputs(true, true);
  const MonitorReportValues rep = node.report();
  EXPECT_TRUE(rep.violation_flags & kBitDelayPremise);
  EXPECT_TRUE(rep.violation_flags & kBitLate);
  EXPECT_FALSE(rep.violation_flags & kBitNonFinite);
  EXPECT_DOUBLE_EQ(rep.storage[6], 1.4);
  EXPECT_DOUBLE_EQ(rep.storage[0], node.last_assembled().v1);
  EXPECT_FALSE(in.non_finite);
  EXPECT_FALSE(in.precondition_violation);
  EXPECT_FALSE(in.sampled_unstable);
  EXPECT_FALSE(in.sensor_frozen);
  EXPECT_EQ(node.summary().sampled_gain_ticks, 2000u);
  EXPECT_NEAR(node.summary().sampled_gain_max_ratio, 1e-3, 1e-12);  // dt K / m = 1e-3 * 1 / 1
  EXPECT_EQ(node.summary().frozen_ticks, 2000u);
  EXPECT_DOUBLE_EQ(in.late_rate, 1.0);
  EXPECT_EQ(node.summary().precondition_violations, 2000u);  // 0.41 s > Tbar_s = 0.4 s
  EXPECT_EQ(node.summary().late_samples, 2000u);
  EXPECT_FALSE(node.summary().history_truncated);
  node.on_reported_own_delay(0.31, 1e-4);  // leader -> follower above Tbar_r = 0.3
  EXPECT_EQ(node.preconditions().delay_violations, 2001u);
  EXPECT_NEAR(node.preconditions().max_delay_s[0], 0.31, 1e-12);
  RtsbtParams p = c.params;
  p.lambda = 1.5;  // lambda Tbar = 1.05
  node.set_params(p);
  peer.kinetic = NAN;
  (void)node.local_step(2.0, x, SideSignals{s, m, m, z, z, x, x, z, 0.0});
  (void)node.on_peer_sample(1.7, x, peer);
  in = node.supervisor_inputs(true, true);
  EXPECT_TRUE(in.precondition_violation);
  EXPECT_TRUE(in.non_finite);
  EXPECT_TRUE(node.report().violation_flags & kBitGainPremise);
  EXPECT_TRUE(node.report().violation_flags & kBitNonFinite);
}
