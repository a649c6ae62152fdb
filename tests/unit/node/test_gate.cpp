#include <gtest/gtest.h>

#include "teleop/node/gate.hpp"

namespace {
using namespace teleop;
using model::VecX;

VecX v3(double x, double y, double z) {
  VecX v(3);
  v << x, y, z;
  return v;
}

struct Rig {
  node::GateConfig cfg;
  std::unique_ptr<node::HoldGate> gate;
  VecX own = v3(0, 0, -1), rX = v3(0.5, 0, -1), rXd = v3(0, 0, 0);
  explicit Rig(bool leader = false) {
    cfg.hold_timeout_s = 0.05;
    cfg.resync_speed_m_s = 0.1;
    cfg.hold_tracks_self = leader;
    gate = std::make_unique<node::HoldGate>(cfg, 3);
    gate->start(own);
  }
  const node::GateOutput& tick(double silence, bool matched = true, bool shutdown = false, bool couple = true) {
    node::GateInput in;
    in.coupling_allowed = couple;
    in.silence_s = silence;
    in.peer_matched = matched;
    in.shutdown = shutdown;
    in.remote_X = &rX;
    in.remote_Xdot = &rXd;
    in.own_X = &own;
    return gate->update(in, 1e-3);
  }
};

TEST(HoldGate, RunPassesThePeerStateThrough) {
  Rig r;
  const auto& o = r.tick(0.001);
  EXPECT_EQ(o.mode, node::GateMode::run);
  EXPECT_TRUE(o.X_ref.isApprox(r.rX));
}

TEST(HoldGate, SilenceBeyondTheTimeoutHoldsAtTheOwnPosition) {
  Rig r;
  EXPECT_EQ(r.tick(0.049).mode, node::GateMode::run);
  const auto& o = r.tick(0.051);
  EXPECT_EQ(o.mode, node::GateMode::hold);
  EXPECT_EQ(o.cause, node::GateCause::peer_silent);
  EXPECT_TRUE(o.changed);
  EXPECT_TRUE(o.X_ref.isApprox(r.own));
  EXPECT_EQ(o.Xdot_ref.norm(), 0.0);
  r.own = v3(0.1, 0, -1);  // the follower's hold point stays fixed
  EXPECT_TRUE(r.tick(1.0).X_ref.isApprox(v3(0, 0, -1)));
}

// A hold entered while the peer moves brakes the reference velocity it found to 0 over
// resync_ramp_s instead of switching it off (a velocity step times the law's damping is a torque
// step: 0.146 Nm per 10 ms in the fault campaign's stop_follower_0.05, 2026-12-25); the hold
// point moves by v0 ramp / 2 while it brakes, then stays.
TEST(HoldGate, HoldBrakesTheReferenceVelocityItFoundWithoutAStep) {
  Rig r;
  r.rXd = v3(0.06, 0, 0);
  for (int k = 0; k < 10; ++k) {
    r.rX += r.rXd * 1e-3;
    (void)r.tick(0.001);
  }
  VecX prev = r.rXd, last_X = r.own;  // run passed the peer's velocity through
  double max_dv = 0.0;
  const VecX at_entry = r.own;
  for (int k = 0; k < 400; ++k) {
    const auto& o = r.tick(1.0);
    ASSERT_EQ(o.mode, node::GateMode::hold);
    max_dv = std::max(max_dv, (o.Xdot_ref - prev).norm());
    prev = o.Xdot_ref;
    last_X = o.X_ref;
  }
  EXPECT_LE(max_dv, 1.5 * 0.06 * 1e-3 / r.cfg.resync_ramp_s + 1e-12);  // smoothstep's steepest slope
  EXPECT_EQ(prev.norm(), 0.0);
  const VecX drift = last_X - at_entry;
  EXPECT_NEAR(drift[0], 0.06 * r.cfg.resync_ramp_s / 2.0, 1e-4);
  EXPECT_TRUE(r.tick(1.0).X_ref.isApprox(at_entry + drift));
}

// A hold shorter than the brake (a 50 ms stall): the resync carries what is left of it, so the
// reference velocity has no step at the hold's end either.
TEST(HoldGate, AHoldShorterThanTheBrakeResyncsWithoutAVelocityStep) {
  Rig r;
  r.rXd = v3(0.06, 0, 0);
  VecX prev = r.rXd;
  double max_dv = 0.0;
  int ticks = 0;
  for (; ticks < 100000; ++ticks) {
    r.rX += r.rXd * 1e-3;
    const double silence = ticks >= 10 && ticks < 60 ? 1.0 : 0.0;
    const auto& o = r.tick(silence);
    if (ticks > 0) max_dv = std::max(max_dv, (o.Xdot_ref - prev).norm());
    prev = o.Xdot_ref;
    if (ticks > 60 && o.mode == node::GateMode::run) break;
  }
  ASSERT_EQ(r.gate->mode(), node::GateMode::run);
  EXPECT_LE(max_dv, 3.0e-3) << "largest change of Xdot_ref in one tick";
}

TEST(HoldGate, LostMatchHoldsWithItsCause) {
  Rig r;
  EXPECT_EQ(r.tick(0.0, false).cause, node::GateCause::peer_unmatched);
}

TEST(HoldGate, LeaderHoldFollowsItsOwnTipSoNoCouplingForce) {
  Rig r(true);
  (void)r.tick(1.0);
  r.own = v3(0.2, 0.1, -1);
  EXPECT_TRUE(r.tick(1.0).X_ref.isApprox(r.own));
}

TEST(HoldGate, PeerBackRampsAtTheResyncSpeedThenRuns) {
  Rig r;
  (void)r.tick(1.0);  // hold at own = (0, 0, -1); the peer is 0.5 m away
  const auto& o = r.tick(0.0);
  EXPECT_EQ(o.mode, node::GateMode::resync);
  VecX prev = o.X_ref;
  int ticks = 1;
  double max_step = 0.0;
  while (r.gate->mode() == node::GateMode::resync && ticks < 100000) {
    const auto& oo = r.tick(0.0);
    max_step = std::max(max_step, (oo.X_ref - prev).norm());
    prev = oo.X_ref;
    ++ticks;
  }
  EXPECT_EQ(r.gate->mode(), node::GateMode::run);
  EXPECT_LE(max_step, 0.1 * 1e-3 + 1e-12);           // never faster than 0.1 m/s
  EXPECT_NEAR(ticks * 1e-3, 0.5 / 0.1 + 0.2, 0.01);  // and not slower: |gap| / speed + the ramp
  EXPECT_TRUE(r.tick(0.0).X_ref.isApprox(r.rX));
}

// An operator moving away faster than the resync speed: the offset still closes at that speed
// relative to the peer, so resync ends after |gap| / speed + ramp (a position ramp would never
// end). The peer's own motion is blended in over the first ramp (0.2 s), so the relative bound
// holds from then on.
TEST(HoldGate, ResyncEndsAfterGapOverSpeedEvenWhenThePeerMovesFasterThanTheRamp) {
  Rig r;
  (void)r.tick(1.0);  // hold at (0, 0, -1); the peer at (0.5, 0, -1), gap 0.5 m
  const double peer_speed = 0.3;
  r.rXd = v3(peer_speed, 0, 0);
  VecX prev_ref = r.tick(0.0).X_ref, prev_peer = r.rX;
  ASSERT_EQ(r.gate->mode(), node::GateMode::resync);
  int ticks = 1;
  double max_rel_step = 0.0;
  while (r.gate->mode() == node::GateMode::resync && ticks < 100000) {
    r.rX += r.rXd * 1e-3;  // the peer walks away at 0.3 m/s
    const auto& o = r.tick(0.0);
    if (ticks > 200) max_rel_step = std::max(max_rel_step, ((o.X_ref - prev_ref) - (r.rX - prev_peer)).norm());
    prev_ref = o.X_ref;
    prev_peer = r.rX;
    ++ticks;
  }
  EXPECT_EQ(r.gate->mode(), node::GateMode::run);
  EXPECT_NEAR(ticks * 1e-3, 0.5 / 0.1 + 0.2, 0.01);
  EXPECT_LE(max_rel_step, 0.1 * 1e-3 + 1e-12);  // relative to the peer, never faster than 0.1 m/s
}

// The reference's velocity has no step when resync starts or ends (a step times the law's damping
// is a torque step: fault campaign finding 3, 0.05-0.09 Nm in one 10 ms row), whether the peer
// stands still (change per tick a dt = 0.5 mm/s while accelerating, at most 2.5 a dt in the last
// braking ticks, where sqrt(2 a d) is sampled coarsely; 1.13 mm/s seen) or walks away at 0.3 m/s (the blend's own
// acceleration, 0.3 m/s x 9 / ramp, at most 13.5 mm/s per tick; it stepped 0.4 m/s at once before).
TEST(HoldGate, ResyncReferenceVelocityHasNoStepAtEitherEnd) {
  for (const double peer_speed : {0.0, 0.3}) {
    Rig r;
    (void)r.tick(1.0);  // hold: Xdot_ref = 0
    r.rXd = v3(peer_speed, 0, 0);
    VecX prev = VecX::Zero(3);
    double max_dv = 0.0;
    int ticks = 0;
    for (; ticks < 100000; ++ticks) {
      r.rX += r.rXd * 1e-3;
      const auto& o = r.tick(0.0);
      max_dv = std::max(max_dv, (o.Xdot_ref - prev).norm());
      prev = o.Xdot_ref;
      if (o.mode == node::GateMode::run) break;
    }
    ASSERT_EQ(r.gate->mode(), node::GateMode::run) << peer_speed;
    max_dv = std::max(max_dv, (r.tick(0.0).Xdot_ref - prev).norm());  // first run tick
    EXPECT_LE(max_dv, peer_speed == 0.0 ? 1.25e-3 : 13.5e-3 + 1e-9) << peer_speed;
  }
}

TEST(HoldGate, ShutdownHolds) {
  Rig r;
  const auto& o = r.tick(0.0, true, true);
  EXPECT_EQ(o.mode, node::GateMode::hold);
  EXPECT_EQ(o.cause, node::GateCause::shutdown);
  EXPECT_EQ(r.tick(0.0, true, true).mode, node::GateMode::hold);  // no resync while shutting down
}

TEST(HoldGate, SupervisorWithholdingCouplingHoldsAndOnlyItsConsentResyncs) {
  Rig r;
  const auto& o = r.tick(0.001, true, false, false);
  EXPECT_EQ(o.mode, node::GateMode::hold);
  EXPECT_EQ(o.cause, node::GateCause::supervisor);
  EXPECT_TRUE(o.X_ref.isApprox(r.own));
  // The peer is live, but the supervisor still withholds coupling: the gate stays in hold.
  EXPECT_EQ(r.tick(0.001, true, false, false).mode, node::GateMode::hold);
  r.own = v3(0.05, 0, -1);  // the law regulates to the hold point: it stays
  EXPECT_TRUE(r.tick(0.001, true, false, false).X_ref.isApprox(v3(0, 0, -1)));
  const auto& back = r.tick(0.001, true, false, true);
  EXPECT_EQ(back.mode, node::GateMode::resync);
  EXPECT_LE((back.X_ref - v3(0, 0, -1)).norm(), 0.1 * 1e-3 + 1e-12);  // bounded first step, no jump
}

TEST(HoldGate, SilenceIsNamedEvenWhenTheSupervisorAlsoWithholds) {
  Rig r;
  EXPECT_EQ(r.tick(0.2, true, false, false).cause, node::GateCause::peer_silent);
}

// A node restarted mid-session finds its peer wherever the operator took it: it holds at its own
// position and closes the gap at the resync speed (fault campaign, kill_follower: before, it
// coupled at once to a leader 0.08 m away).
TEST(HoldGate, ALateJoinerHoldsWhereItIsAndResyncsWithoutAJump) {
  Rig r;
  r.gate->start(r.own, /*joined_late=*/true);
  EXPECT_EQ(r.gate->mode(), node::GateMode::hold);
  const node::GateOutput& o = r.tick(0.0);
  EXPECT_EQ(o.mode, node::GateMode::resync);
  EXPECT_EQ(o.cause, node::GateCause::peer_back);
  EXPECT_LT((o.X_ref - r.own).norm(), 0.1 * 1e-3 + 1e-12)
      << "the first reference is its own position, one ramp step on";
  int ticks = 1;
  while (r.gate->mode() == node::GateMode::resync && ticks < 10000) {
    (void)r.tick(0.0);
    ++ticks;
  }
  EXPECT_EQ(r.gate->mode(), node::GateMode::run);
  EXPECT_NEAR(ticks, 5200, 5) << "0.5 m at 0.1 m/s, plus the 0.2 s ramp";
  EXPECT_STREQ(node::to_string(node::GateCause::late_join), "late_join");
}

}  // namespace
