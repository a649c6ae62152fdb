// Supervisor state machine (see supervisor.hpp for the modes).
#include "teleop/monitor/supervisor.hpp"

#include <algorithm>

namespace teleop::monitor {

namespace {
// C^1 ramp: zero slope at both ends, so the commanded torque has no kink steps.
double smoothstep(double p) noexcept {
  p = std::clamp(p, 0.0, 1.0);
  return p * p * (3.0 - 2.0 * p);
}
}  // namespace

Cause Supervisor::violation(const SupervisorInputs& in) const noexcept {
  if (in.precondition_violation) return Cause::kPrecondition;
  if (in.chatter) return Cause::kChatter;
  if (in.dissipation_violation) return Cause::kDissipation;
  if (in.bound_violation) return Cause::kBound;
  return Cause::kNone;
}

void Supervisor::go(double t, Mode to, Cause cause) noexcept {
  log_[log_n_ % kLogCapacity] = Transition{t, out_.mode, to, cause};
  ++log_n_;
  out_.mode = to;
  out_.changed = true;
  mode_since_ = t;
  ready_since_ = clear_since_ = violation_since_ = -1.0;
}

void Supervisor::reset(double t) noexcept {
  if (out_.mode == Mode::kFault) go(t, Mode::kSync, Cause::kReset);
}

const SupervisorOutputs& Supervisor::step(double t, double dt, const SupervisorInputs& in) noexcept {
  out_.changed = false;
  const Cause v = violation(in);
  const bool late_clear = in.late_rate < cfg_.late_recover;
  const bool all_clear = in.peer_alive && in.peer_synced && late_clear && v == Cause::kNone;
  // The follower couples only while its leader does: a held leader is free in the operator's
  // hand, and a follower still running would follow it without the operator feeling anything.
  const bool follower = cfg_.role == Role::kFollower;
  if (in.non_finite && out_.mode != Mode::kFault) go(t, Mode::kFault, Cause::kNonFinite);
  if (in.sensor_frozen && out_.mode != Mode::kFault) go(t, Mode::kFault, Cause::kSensorFrozen);
  // Not a degraded mode: no lambda makes a sampled-unstable velocity feedback stable, and the
  // hold by reference runs the same feedback.
  if (in.sampled_unstable && out_.mode != Mode::kFault) go(t, Mode::kFault, Cause::kSampledUnstable);
  switch (out_.mode) {
    case Mode::kSync:
      if (in.peer_alive && in.peer_synced && (!follower || (!in.peer_holds && in.peer_gap_m <= cfg_.couple_gap_m))) {
        if (ready_since_ < 0.0) ready_since_ = t;
        if (t - ready_since_ >= cfg_.sync_settle_s) go(t, Mode::kRun, Cause::kPeerReady);
      } else {
        ready_since_ = -1.0;
      }
      break;
    case Mode::kRun:
      if (!in.peer_alive)
        go(t, Mode::kHold, Cause::kPeerLost);
      else if (follower && in.peer_holds)
        go(t, Mode::kHold, Cause::kPeerHolds);
      else if (in.late_rate >= cfg_.late_hold)
        go(t, Mode::kHold, Cause::kLateRate);
      else if (in.late_rate >= cfg_.late_degrade)
        go(t, Mode::kDegraded, Cause::kLateRate);
      else if (v != Cause::kNone)
        go(t, Mode::kDegraded, v);
      break;
    case Mode::kDegraded:
      if (!in.peer_alive) {
        go(t, Mode::kHold, Cause::kPeerLost);
        break;
      }
      if (follower && in.peer_holds) {
        go(t, Mode::kHold, Cause::kPeerHolds);
        break;
      }
      if (in.late_rate >= cfg_.late_hold) {
        go(t, Mode::kHold, Cause::kLateRate);
        break;
      }
      if (v != Cause::kNone) {
        if (violation_since_ < 0.0) violation_since_ = t;
        if (t - violation_since_ >= cfg_.violation_hold_s) {
          go(t, Mode::kHold, Cause::kViolationPersists);
          break;
        }
      } else {
        violation_since_ = -1.0;
      }
      if (all_clear) {
        if (clear_since_ < 0.0) clear_since_ = t;
        if (t - clear_since_ >= cfg_.recover_clear_s && t - mode_since_ >= cfg_.degraded_min_s) {
          go(t, Mode::kRun, Cause::kRecovered);
        }
      } else {
        clear_since_ = -1.0;
      }
      break;
    case Mode::kHold:
      if (all_clear) {
        if (clear_since_ < 0.0) clear_since_ = t;
        if (t - clear_since_ >= cfg_.recover_clear_s) go(t, Mode::kSync, Cause::kRecovered);
      } else {
        clear_since_ = -1.0;
      }
      break;
    case Mode::kFault:
      break;
  }

  const Mode m = out_.mode;
  const bool coupled = m == Mode::kRun || m == Mode::kDegraded;
  if (m == Mode::kFault) {
    progress_ = 0.0;
  } else if (coupled) {
    progress_ = std::min(1.0, progress_ + (cfg_.ramp_up_s > 0.0 ? dt / cfg_.ramp_up_s : 1.0));
  } else {
    // Ramp out at the faster rate, from wherever the ramp stands (no jump).
    progress_ = std::max(0.0, progress_ - (cfg_.ramp_down_s > 0.0 ? dt / cfg_.ramp_down_s : 1.0));
  }
  out_.ramp = smoothstep(progress_);
  out_.lambda_factor = m == Mode::kDegraded ? cfg_.degrade_lambda_factor : 1.0;
  out_.follower_hold = cfg_.role == Role::kFollower && !coupled;
  out_.actuators_off = m == Mode::kFault;
  out_.leader_damping = 0.0;
  if (cfg_.role == Role::kLeader) {
    if (!coupled)
      out_.leader_damping = cfg_.leader_damping;
    else if (m == Mode::kDegraded)
      out_.leader_damping = cfg_.degraded_leader_damping;
  }
  return out_;
}

}  // namespace teleop::monitor
