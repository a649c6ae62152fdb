// Every count of the monitors comes with its denominator: peer records offered -> assembled ->
// windows checked, each shortfall counted by its reason, so that "0 violations" of nothing
// checked cannot read as a pass (summary.json "checks").
#include <gtest/gtest.h>

#include "teleop/monitor/node_monitor.hpp"

using namespace teleop::monitor;
using teleop::model::MatQ;
using teleop::model::VecQ;
using teleop::model::VecX;

TEST(NodeMonitorDenominators, EveryPeerSampleIsCheckedOrSkippedForOneNamedReason) {
  NodeMonitorConfig c;
  c.side = Side::kLeader;
  c.params.lambda = 1.0;
  c.params.tbar_s = 0.1;
  c.params.tbar_r = 0.1;
  c.dissipation.window_s = 0.05;
  NodeMonitor node(c);
  VecQ s = VecQ::Constant(3, 0.1);
  MatQ m = MatQ::Identity(3, 3);
  VecX x = VecX::Constant(3, 0.2), z = VecX::Zero(3);
  LocalTerms peer;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    (void)node.local_step(t, x, SideSignals{s, m, m, z, z, x, x, z, 0.0});
    if (k < 100) continue;
    // 100-199: no local record that old yet for some (too old / too new are the assembler's);
    // 1000-1199 lambda moving, 2000-2099 uncoupled, one 20 ms gap at 2500.
    if (k >= 2500 && k < 2520) continue;
    const CheckGate g = (k >= 1000 && k < 1200)   ? CheckGate::kLambdaMoving
                        : (k >= 2000 && k < 2100) ? CheckGate::kUncoupled
                                                  : CheckGate::kChecked;
    (void)node.on_peer_sample(t - 0.1, x, peer, g);
  }
  (void)node.on_peer_sample(-5.0, x, peer);  // older than any local record
  const MonitorSummary sm = node.summary();
  EXPECT_EQ(sm.peer_samples, 2900u - 20u + 1u);
  EXPECT_EQ(sm.peer_samples, sm.assembled + sm.not_assembled_too_old + sm.not_assembled_too_new +
                                 sm.not_assembled_empty + sm.not_assembled_non_finite);
  EXPECT_EQ(sm.not_assembled_too_old, 1u);
  EXPECT_EQ(sm.assembled, sm.dissipation_windows + sm.skipped_lambda_moving + sm.skipped_uncoupled +
                              sm.skipped_non_finite + sm.skipped_gap + sm.skipped_warming_up +
                              sm.skipped_law_not_covered);
  EXPECT_EQ(sm.skipped_law_not_covered, 0u);
  EXPECT_EQ(sm.skipped_lambda_moving, 200u);
  EXPECT_EQ(sm.skipped_uncoupled, 100u);
  EXPECT_EQ(sm.skipped_gap, 1u);
  // After each restart (start, after the two invalid stretches, after the gap) a window must fill.
  EXPECT_GT(sm.skipped_warming_up, 4u * 40u);
  EXPECT_LT(sm.skipped_warming_up, 4u * 60u);
  EXPECT_GT(sm.dissipation_windows, 2000u);
}

// A storage built on M^0 != M is off by at most rho 1/2 s^T M^0 s at each end of a window: the
// check allows exactly that, and not more.
TEST(DissipationCheckAllowance, CoversAnInertiaErrorOfRhoTimesTheKineticTerm) {
  DissipationConfig c;
  c.window_s = 0.05;
  auto run = [&](double rho, double jump_fraction) {
    DissipationCheck d(c);
    bool violated = false;
    const double kinetic = 0.2;  // 1/2 s^T M^0 s at every sample
    for (int k = 0; k < 200; ++k) {
      const double t = k * 1e-3;
      // A storage that jumps by jump_fraction * rho * 2 * kinetic at t = 0.1 s with nothing dissipated.
      const double v = 1.0 + (k >= 100 ? jump_fraction * rho * 2.0 * kinetic : 0.0);
      const auto r = d.push(t, v, 0.0, 0.0, 0.0, true, rho * kinetic);
      violated = violated || r.violated;
    }
    return violated;
  };
  EXPECT_FALSE(run(1.0, 0.99));  // within rho (K(t) + K(t - W))
  EXPECT_TRUE(run(1.0, 1.05));   // beyond it
  EXPECT_FALSE(run(0.0, 0.0));
  // Without the allowance the same 0.99 jump is a violation: the allowance is what spares it.
  DissipationCheck d(c);
  bool violated = false;
  for (int k = 0; k < 200; ++k)
    violated = violated || d.push(k * 1e-3, k >= 100 ? 1.0 + 0.99 * 0.4 : 1.0, 0.0, 0.0).violated;
  EXPECT_TRUE(violated);
}

// ATSBT: the dissipation inequality of Thm 4.1 does not cover the adaptive law (its storage adds
// the parameter error, unknown to a node): every assembled sample is skipped, by that reason.
TEST(NodeMonitorDenominators, AdaptiveLawChecksNoWindowAndSaysWhy) {
  NodeMonitorConfig c;
  c.side = Side::kFollower;
  c.params.lambda = 1.0;
  c.params.tbar_s = 0.1;
  c.params.tbar_r = 0.1;
  c.law_covered = false;
  NodeMonitor node(c);
  VecQ s = VecQ::Constant(3, 0.1);
  MatQ m = MatQ::Identity(3, 3);
  VecX x = VecX::Constant(3, 0.2), z = VecX::Zero(3);
  LocalTerms peer;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 1e-3;
    (void)node.local_step(t, x, SideSignals{s, m, m, z, z, x, x, z, 0.0});
    if (k >= 100) (void)node.on_peer_sample(t - 0.1, x, peer);
  }
  const MonitorSummary sm = node.summary();
  EXPECT_EQ(sm.assembled, 900u);
  EXPECT_EQ(sm.dissipation_windows, 0u);
  EXPECT_EQ(sm.skipped_law_not_covered, 900u);
  EXPECT_FALSE(node.supervisor_inputs(true, true).dissipation_violation);
}
