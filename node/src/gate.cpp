#include "teleop/node/gate.hpp"

namespace teleop::node {

const char* to_string(GateMode m) noexcept {
  switch (m) {
    case GateMode::sync: return "sync";
    case GateMode::run: return "run";
    case GateMode::hold: return "hold";
    case GateMode::resync: return "resync";
  }
  return "unknown";
}

const char* to_string(GateCause c) noexcept {
  switch (c) {
    case GateCause::none: return "none";
    case GateCause::session_start: return "session_start";
    case GateCause::peer_silent: return "peer_silent";
    case GateCause::peer_unmatched: return "peer_unmatched";
    case GateCause::peer_not_alive: return "peer_not_alive";
    case GateCause::peer_back: return "peer_back";
    case GateCause::resync_done: return "resync_done";
    case GateCause::shutdown: return "shutdown";
    case GateCause::supervisor: return "supervisor";
  }
  return "unknown";
}

HoldGate::HoldGate(const GateConfig& c, int task_dim) : c_(c) {
  out_.X_ref = model::VecX::Zero(task_dim);
  out_.Xdot_ref = model::VecX::Zero(task_dim);
  held_ = model::VecX::Zero(task_dim);
  offset_ = model::VecX::Zero(task_dim);
}

void HoldGate::enter(GateMode m, GateCause c) noexcept {
  out_.mode = m;
  out_.cause = c;
  out_.changed = true;
}

void HoldGate::start(const model::VecX& own_X) noexcept {
  held_ = own_X;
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
    const GateCause why = in.shutdown ? GateCause::shutdown
                          : !in.peer_matched ? GateCause::peer_unmatched
                          : !in.peer_alive   ? GateCause::peer_not_alive
                          : !live            ? GateCause::peer_silent
                                             : GateCause::supervisor;
    // Hold where we are now (not where the last reference was): no step in position.
    held_ = in.own_X != nullptr ? *in.own_X : out_.X_ref;
    enter(GateMode::hold, why);
  } else if (out_.mode == GateMode::hold && couple && !in.shutdown) {
    offset_ = held_ - *in.remote_X;  // the reference starts where the hold left it: no jump
    enter(GateMode::resync, GateCause::peer_back);
  }
  switch (out_.mode) {
    case GateMode::run:
      out_.X_ref = *in.remote_X;
      out_.Xdot_ref = *in.remote_Xdot;
      break;
    case GateMode::hold:
      if (c_.hold_tracks_self && in.own_X != nullptr) held_ = *in.own_X;
      out_.X_ref = held_;
      out_.Xdot_ref.setZero();
      break;
    case GateMode::resync: {
      // The offset to the peer's (moving) state closes at the resync speed.
      const double n = offset_.norm();
      const double max_step = c_.resync_speed_m_s * dt;
      if (n <= max_step) {  // the last step is bounded too: no snap onto the peer
        offset_.setZero();
        held_ = *in.remote_X;
        out_.X_ref = *in.remote_X;
        out_.Xdot_ref = *in.remote_Xdot;
        enter(GateMode::run, GateCause::resync_done);
        break;
      }
      const model::VecX closing = offset_ * (max_step / n);
      offset_ -= closing;
      held_ = *in.remote_X + offset_;
      out_.X_ref = held_;
      out_.Xdot_ref = *in.remote_Xdot - closing / dt;
      break;
    }
    case GateMode::sync: break;
  }
  return out_;
}

}  // namespace teleop::node
