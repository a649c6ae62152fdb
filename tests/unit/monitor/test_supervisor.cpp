#include <gtest/gtest.h>

#include <cmath>

#include "teleop/monitor/supervisor.hpp"

using namespace teleop::monitor;

namespace {
SupervisorInputs healthy() {
  SupervisorInputs in;
  in.peer_alive = true;
  in.peer_synced = true;
  return in;
}

struct Driver {
  Supervisor sup;
  double t = 0;
  static constexpr double dt = 1e-3;
  explicit Driver(const SupervisorConfig& c) : sup(c) {}
  void run_for(double seconds, const SupervisorInputs& in) {
    const int n = static_cast<int>(std::lround(seconds / dt));
    for (int i = 0; i < n; ++i) {
      t += dt;
      (void)sup.step(t, dt, in);
    }
  }
};
}  // namespace

TEST(Supervisor, SyncToRunAfterSettleThenRampsInSmoothly) {
  SupervisorConfig c;
  c.sync_settle_s = 0.5;
  c.ramp_up_s = 2.0;
  Driver d(c);
  d.run_for(0.3, SupervisorInputs{});  // no peer
  EXPECT_EQ(d.sup.mode(), Mode::kSync);
  d.run_for(0.45, healthy());
  EXPECT_EQ(d.sup.mode(), Mode::kSync);
  d.run_for(0.1, healthy());
  EXPECT_EQ(d.sup.mode(), Mode::kRun);
  double prev = d.sup.outputs().ramp;
  double max_step = 0;
  for (int i = 0; i < 2500; ++i) {
    d.t += d.dt;
    const auto& o = d.sup.step(d.t, d.dt, healthy());
    EXPECT_GE(o.ramp, prev);
    max_step = std::max(max_step, o.ramp - prev);
    prev = o.ramp;
  }
  EXPECT_DOUBLE_EQ(prev, 1.0);
  EXPECT_LE(max_step, 1.5 * d.dt / 2.0 + 1e-12);  // smoothstep slope <= 1.5 / ramp_up_s
  EXPECT_EQ(d.sup.log(0).to, Mode::kRun);
  EXPECT_EQ(d.sup.log(0).cause, Cause::kPeerReady);
}

TEST(Supervisor, LateRateDegradesWithHysteresis) {
  SupervisorConfig c;
  Driver d(c);
  d.run_for(1.0, healthy());
  ASSERT_EQ(d.sup.mode(), Mode::kRun);
  SupervisorInputs in = healthy();
  in.late_rate = 0.06;
  d.run_for(0.01, in);
  EXPECT_EQ(d.sup.mode(), Mode::kDegraded);
  EXPECT_DOUBLE_EQ(d.sup.outputs().lambda_factor, c.degrade_lambda_factor);
  in.late_rate = 0.03;  // between recover (0.01) and degrade (0.05): stays degraded
  d.run_for(5.0, in);
  EXPECT_EQ(d.sup.mode(), Mode::kDegraded);
  in.late_rate = 0.0;
  d.run_for(c.recover_clear_s - 0.1, in);
  EXPECT_EQ(d.sup.mode(), Mode::kDegraded);  // not clear for long enough yet
  d.run_for(0.2, in);
  EXPECT_EQ(d.sup.mode(), Mode::kRun);
  EXPECT_EQ(d.sup.log(d.sup.log_size() - 1).cause, Cause::kRecovered);
}

TEST(Supervisor, PeerLostHoldsFollowerAndRampsOutThenResyncs) {
  SupervisorConfig c;
  c.ramp_down_s = 0.1;
  Driver d(c);
  d.run_for(4.0, healthy());
  ASSERT_DOUBLE_EQ(d.sup.outputs().ramp, 1.0);
  SupervisorInputs lost = healthy();
  lost.peer_alive = false;
  d.run_for(0.001, lost);
  EXPECT_EQ(d.sup.mode(), Mode::kHold);
  EXPECT_TRUE(d.sup.outputs().follower_hold);
  EXPECT_GT(d.sup.outputs().ramp, 0.9);  // no step: ramps out
  d.run_for(0.1, lost);
  EXPECT_DOUBLE_EQ(d.sup.outputs().ramp, 0.0);
  d.run_for(1.0, healthy());
  EXPECT_EQ(d.sup.mode(), Mode::kHold);  // must be clear for recover_clear_s
  d.run_for(1.1, healthy());
  EXPECT_EQ(d.sup.mode(), Mode::kSync);
  d.run_for(0.6, healthy());
  EXPECT_EQ(d.sup.mode(), Mode::kRun);
  EXPECT_LT(d.sup.outputs().ramp, 0.1);  // ramping in again from zero
  EXPECT_EQ(d.sup.log(1).cause, Cause::kPeerLost);
}

TEST(Supervisor, LeaderIsDampedOutsideRun) {
  SupervisorConfig c;
  c.role = Role::kLeader;
  Driver d(c);
  d.run_for(0.1, SupervisorInputs{});
  EXPECT_DOUBLE_EQ(d.sup.outputs().leader_damping, c.leader_damping);
  EXPECT_FALSE(d.sup.outputs().follower_hold);
  d.run_for(1.0, healthy());
  EXPECT_DOUBLE_EQ(d.sup.outputs().leader_damping, 0.0);
  SupervisorInputs v = healthy();
  v.dissipation_violation = true;
  d.run_for(0.01, v);
  EXPECT_EQ(d.sup.mode(), Mode::kDegraded);
  EXPECT_EQ(d.sup.log(d.sup.log_size() - 1).cause, Cause::kDissipation);
  EXPECT_DOUBLE_EQ(d.sup.outputs().leader_damping, c.degraded_leader_damping);
}

TEST(Supervisor, PersistentViolationInDegradedGoesToHold) {
  SupervisorConfig c;
  Driver d(c);
  d.run_for(1.0, healthy());
  SupervisorInputs v = healthy();
  v.precondition_violation = true;
  d.run_for(c.violation_hold_s - 0.1, v);
  EXPECT_EQ(d.sup.mode(), Mode::kDegraded);
  d.run_for(0.2, v);
  EXPECT_EQ(d.sup.mode(), Mode::kHold);
  EXPECT_EQ(d.sup.log(d.sup.log_size() - 1).cause, Cause::kViolationPersists);
}

TEST(Supervisor, NonFiniteFaultsAndLatchesUntilReset) {
  SupervisorConfig c;
  Driver d(c);
  d.run_for(1.0, healthy());
  SupervisorInputs bad = healthy();
  bad.non_finite = true;
  d.run_for(0.001, bad);
  EXPECT_EQ(d.sup.mode(), Mode::kFault);
  EXPECT_DOUBLE_EQ(d.sup.outputs().ramp, 0.0);
  d.run_for(5.0, healthy());
  EXPECT_EQ(d.sup.mode(), Mode::kFault);
  d.sup.reset(d.t);
  EXPECT_EQ(d.sup.mode(), Mode::kSync);
  EXPECT_EQ(d.sup.log(d.sup.log_size() - 1).cause, Cause::kReset);
  EXPECT_EQ(to_string(Mode::kFault), "fault");
  EXPECT_EQ(to_string(Cause::kNonFinite), "non_finite");
}

TEST(Supervisor, TransitionLogKeepsTheNewestWhenFull) {
  SupervisorConfig c;
  c.sync_settle_s = 0.0;
  c.recover_clear_s = 0.0;
  c.degraded_min_s = 0.0;
  Driver d(c);
  SupervisorInputs lost = healthy();
  lost.peer_alive = false;
  for (int i = 0; i < 100; ++i) {
    d.run_for(0.003, healthy());
    d.run_for(0.001, lost);
  }
  EXPECT_GT(d.sup.transitions(), Supervisor::kLogCapacity);
  EXPECT_EQ(d.sup.log_size(), Supervisor::kLogCapacity);
  for (std::size_t i = 1; i < d.sup.log_size(); ++i) EXPECT_GE(d.sup.log(i).t, d.sup.log(i - 1).t);
  EXPECT_NEAR(d.sup.log(d.sup.log_size() - 1).t, d.t, 0.0035);
}

// A follower couples only while its leader does, and only near the leader's tip: a held leader
// is free in the operator's hand, and a follower re-coupled metres from it winds up reaching for
// it (two of five supervised Gilbert-Elliott runs whipped that way, docs/monitor.md).
TEST(Supervisor, FollowerCouplesOnlyNearACoupledLeaderAndHoldsWhileItsLeaderHolds) {
  SupervisorConfig c;
  c.couple_gap_m = 0.25;
  Driver d(c);
  SupervisorInputs far = healthy();
  far.peer_gap_m = 0.4;
  d.run_for(3.0, far);
  EXPECT_EQ(d.sup.mode(), Mode::kSync);  // alive and synced, but 0.4 m away
  SupervisorInputs near = healthy();
  near.peer_gap_m = 0.2;
  d.run_for(0.45, near);
  EXPECT_EQ(d.sup.mode(), Mode::kSync);  // the settle time counts from when it came near
  d.run_for(0.1, near);
  ASSERT_EQ(d.sup.mode(), Mode::kRun);
  EXPECT_EQ(d.sup.log(0).cause, Cause::kPeerReady);
  // In run the gap may grow (the operator pushes): no hold for that alone.
  far.peer_gap_m = 1.5;
  d.run_for(1.0, far);
  EXPECT_EQ(d.sup.mode(), Mode::kRun);
  // The leader reports hold: the follower holds at once, by its reference (follower_hold).
  SupervisorInputs leader_holds = far;
  leader_holds.peer_holds = true;
  d.run_for(0.001, leader_holds);
  EXPECT_EQ(d.sup.mode(), Mode::kHold);
  EXPECT_EQ(d.sup.log(d.sup.log_size() - 1).cause, Cause::kPeerHolds);
  EXPECT_TRUE(d.sup.outputs().follower_hold);
  // Clear for recover_clear_s -> sync; it stays there while the leader holds or is far.
  d.run_for(c.recover_clear_s + 0.1, far);
  EXPECT_EQ(d.sup.mode(), Mode::kSync);
  d.run_for(2.0, leader_holds);
  EXPECT_EQ(d.sup.mode(), Mode::kSync);
  SupervisorInputs near_holding = near;
  near_holding.peer_holds = true;
  d.run_for(2.0, near_holding);
  EXPECT_EQ(d.sup.mode(), Mode::kSync);
  d.run_for(0.6, near);
  EXPECT_EQ(d.sup.mode(), Mode::kRun);
  // Degraded too: a holding leader takes the follower to hold.
  SupervisorInputs late = near;
  late.late_rate = 0.06;
  d.run_for(0.01, late);
  ASSERT_EQ(d.sup.mode(), Mode::kDegraded);
  late.peer_holds = true;
  d.run_for(0.001, late);
  EXPECT_EQ(d.sup.mode(), Mode::kHold);
}

// The leader's rules do not change: it couples to a held follower at any distance (its law pulls
// it to the follower's hold point), and a holding follower does not take it to hold.
TEST(Supervisor, LeaderCouplesAtAnyGapAndIgnoresAHoldingFollower) {
  SupervisorConfig c;
  c.role = Role::kLeader;
  Driver d(c);
  SupervisorInputs in = healthy();
  in.peer_gap_m = 3.0;
  in.peer_holds = true;
  d.run_for(0.6, in);
  EXPECT_EQ(d.sup.mode(), Mode::kRun);
  d.run_for(1.0, in);
  EXPECT_EQ(d.sup.mode(), Mode::kRun);
}
