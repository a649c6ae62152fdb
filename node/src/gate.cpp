#include "teleop/node/gate.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::node {

const char* to_string(GateMode m) noexcept {
  switch (m) {
    case GateMode::sync:
      return "sync";
    case GateMode::run:
      return "run";
    case GateMode::hold:
      return "hold";
    case GateMode::resync:
      return "resync";
  }
  return "unknown";
}

const char* to_string(GateCause c) noexcept {
  switch (c) {
    case GateCause::none:
      return "none";
    case GateCause::session_start:
      return "session_start";
    case GateCause::peer_silent:
      return "peer_silent";
    case GateCause::peer_unmatched:
      return "peer_unmatched";
    case GateCause::peer_not_alive:
      return "peer_not_alive";
    case GateCause::peer_back:
      return "peer_back";
    case GateCause::resync_done:
      return "resync_done";
    case GateCause::shutdown:
      return "shutdown";
    case GateCause::supervisor:
      return "supervisor";
    case GateCause::late_join:
      return "late_join";
  }
  return "unknown";
}

HoldGate::HoldGate(const GateConfig& c, int task_dim) : c_(c) {
  out_.X_ref = model::VecX::Zero(task_dim);
  out_.Xdot_ref = model::VecX::Zero(task_dim);
  held_ = model::VecX::Zero(task_dim);
  offset_ = model::VecX::Zero(task_dim);
  remote0_ = model::VecX::Zero(task_dim);
  brake_v0_ = model::VecX::Zero(task_dim);
  brake_s_ = 1e300;  // nothing to brake
}

void HoldGate::brake(double dt) noexcept {
  const double ramp = std::max(c_.resync_ramp_s, dt);
  brake_v_.setZero(brake_v0_.size());
  if (brake_s_ >= ramp) return;
  brake_s_ = std::min(brake_s_ + dt, ramp);
  const double tau = brake_s_ / ramp;
  brake_v_ = (1.0 - tau * tau * (3.0 - 2.0 * tau)) * brake_v0_;
}

void HoldGate::enter(GateMode m, GateCause c) noexcept {
  out_.mode = m;
  out_.cause = c;
  out_.changed = true;
}

void HoldGate::start(const model::VecX& own_X, bool joined_late) noexcept {
  held_ = own_X;
  out_.X_ref = own_X;
  out_.Xdot_ref.setZero();
  brake_s_ = 1e300;
  if (joined_late)
    enter(GateMode::hold, GateCause::late_join);
  else
    enter(GateMode::run, GateCause::session_start);
}

const GateOutput& HoldGate::update(const GateInput& in, double dt) noexcept {
  out_.changed = false;
  const bool have_remote = in.remote_X != nullptr && in.remote_Xdot != nullptr;
  if (out_.mode == GateMode::sync) {
    if (have_remote) {
      out_.X_ref = *in.remote_X;
      out_.Xdot_ref = *in.remote_Xdot;
    }
    return out_;
  }
  const bool live = in.silence_s <= c_.hold_timeout_s && in.peer_matched && in.peer_alive && have_remote;
  const bool couple = live && in.coupling_allowed;
  if (out_.mode != GateMode::hold && (!couple || in.shutdown)) {
    const GateCause why = in.shutdown        ? GateCause::shutdown
                          : !in.peer_matched ? GateCause::peer_unmatched
                          : !in.peer_alive   ? GateCause::peer_not_alive
                          : !live            ? GateCause::peer_silent
                                             : GateCause::supervisor;
    // Hold where we are now (not where the last reference was): no step in position; and brake
    // the reference velocity of the last tick to 0 (brake()): no step in velocity either.
    held_ = in.own_X != nullptr ? *in.own_X : out_.X_ref;
    brake_v0_ = out_.Xdot_ref;
    brake_s_ = c_.hold_tracks_self ? 1e300 : 0.0;
    enter(GateMode::hold, why);
  } else if (out_.mode == GateMode::hold && couple && !in.shutdown) {
    offset_ = held_ - *in.remote_X;  // the reference starts where the hold left it: no jump
    remote0_ = *in.remote_X;
    closing_speed_ = 0.0;
    blend_s_ = 0.0;
    enter(GateMode::resync, GateCause::peer_back);
  }
  switch (out_.mode) {
    case GateMode::run:
      out_.X_ref = *in.remote_X;
      out_.Xdot_ref = *in.remote_Xdot;
      break;
    case GateMode::hold:
      if (c_.hold_tracks_self && in.own_X != nullptr) held_ = *in.own_X;
      brake(dt);
      held_.noalias() += brake_v_ * dt;
      out_.X_ref = held_;
      out_.Xdot_ref = brake_v_;
      break;
    case GateMode::resync: {
      // A hold shorter than the brake: what is left of it moves the offset (and is in Xdot_ref).
      brake(dt);
      offset_.noalias() += brake_v_ * dt;
      // Relative to the peer, the offset closes on a trapezoidal speed profile: accelerate to the
      // resync speed in resync_ramp_s, brake on sqrt(2 a d) so the last step lands at about
      // 2 a dt (1 mm/s at the defaults) instead of switching the closing speed off at once.
      const double ramp = std::max(c_.resync_ramp_s, dt);
      const double v = c_.resync_speed_m_s, a = v / ramp;
      const double n = offset_.norm();
      closing_speed_ = std::min({v, closing_speed_ + a * dt, std::sqrt(2.0 * a * n)});
      const double step = std::min(closing_speed_ * dt, n);
      out_.Xdot_ref = *in.remote_Xdot;
      if (n > 0.0) {
        out_.Xdot_ref.noalias() -= offset_ * (step / (n * dt));
        offset_ *= (n - step) / n;
      }
      // The peer's motion since the resync began enters with a smoothstep weight w over the same
      // ramp: at the start the reference is at rest where the hold left it (Xdot_ref = 0).
      blend_s_ = std::min(blend_s_ + dt, ramp);
      const double tau = blend_s_ / ramp;
      const double w = tau * tau * (3.0 - 2.0 * tau), w_dot = 6.0 * tau * (1.0 - tau) / ramp;
      if (offset_.isZero(0.0) && tau >= 1.0) {
        held_ = *in.remote_X;
        out_.X_ref = *in.remote_X;
        out_.Xdot_ref = *in.remote_Xdot;
        enter(GateMode::run, GateCause::resync_done);
        break;
      }
      out_.Xdot_ref.noalias() -= (1.0 - w) * *in.remote_Xdot;
      out_.Xdot_ref.noalias() += w_dot * (*in.remote_X - remote0_);
      out_.Xdot_ref.noalias() += brake_v_;
      held_ = remote0_ + w * (*in.remote_X - remote0_) + offset_;
      out_.X_ref = held_;
      break;
    }
    case GateMode::sync:
      break;
  }
  return out_;
}

}  // namespace teleop::node
