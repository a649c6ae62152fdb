#include "teleop/control/task_space_law.hpp"

#include "teleop/model/basis_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::control {

using model::MatQ;
using model::MatQX;
using model::MatX;
using model::MatXQ;
using model::VecP;
using model::VecQ;
using model::VecX;

namespace {
[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw std::invalid_argument("control." + field + ": " + why);
}
std::string size_msg(Eigen::Index expected, Eigen::Index got) {
  return "wrong size: expected " + std::to_string(expected) + ", got " + std::to_string(got);
}
}  // namespace

void validate(const LawParams& p, int dof, int task_dim, int num_params) {
  // Written as !(x >= 0) so that NaN fails too (a NaN compares false both ways).
  if (!(p.lambda > 0) || !std::isfinite(p.lambda)) bad("lambda", "must be finite and > 0");
  if (!(p.k_r >= 0) || !std::isfinite(p.k_r)) bad("k_r", "must be finite and >= 0");
  if (!(p.k_J >= 0) || !std::isfinite(p.k_J)) bad("k_J", "must be finite and >= 0");
  if (p.K.size() != dof) bad("K", size_msg(dof, p.K.size()));
  if (!p.K.allFinite() || !(p.K.array() > 0).all()) bad("K", "every entry must be finite and > 0");
  if (p.theta0.size() != num_params) bad("theta0", size_msg(num_params, p.theta0.size()));
  if (!p.theta0.allFinite()) bad("theta0", "every entry must be finite");
  if (!(p.robust.gamma >= 0) || !std::isfinite(p.robust.gamma)) bad("robust.gamma", "must be finite and >= 0");
  // The explicit law divides by its layer widths; the implicit one also takes 0 (set-valued).
  const bool implicit = p.discretization == Discretization::kImplicit;
  const auto layer_ok = [implicit](double w) {
    return implicit ? (w >= 0 && std::isfinite(w)) : (w > 0 && std::isfinite(w));
  };
  const char* layer_why = implicit ? "must be >= 0 (0 = set-valued)" : "must be > 0 (the explicit law divides by it)";
  if (!layer_ok(p.robust.epsilon)) bad("robust.epsilon", layer_why);
  if (p.disturbance.enabled) {
    if (!(p.disturbance.eta >= 0) || !std::isfinite(p.disturbance.eta))
      bad("disturbance.eta", "must be finite and >= 0");
    if (!layer_ok(p.disturbance.varepsilon)) bad("disturbance.varepsilon", layer_why);
    if (p.disturbance.w0.size() != 0 && p.disturbance.w0.size() != task_dim)
      bad("disturbance.w0", size_msg(task_dim, p.disturbance.w0.size()));
  }
  if (p.kind == LawKind::kAdaptive) {
    if (p.adaptive.gamma_diag.size() != num_params)
      bad("adaptive.Gamma", size_msg(num_params, p.adaptive.gamma_diag.size()));
    if (!p.adaptive.gamma_diag.allFinite() || !(p.adaptive.gamma_diag.array() >= 0).all())
      bad("adaptive.Gamma", "entries must be finite and >= 0");
  }
  if (!(p.K_sampled_cap >= 0) || !std::isfinite(p.K_sampled_cap)) bad("K_sampled_cap", "must be >= 0 (0 = off)");
  if (!(p.observer_gain >= 0 && p.observer_gain < 1)) bad("observer_gain", "must be in [0, 1)");
  if (!(p.limits.tau_max > 0)) bad("limits.tau_max", "must be > 0");
  if (!(p.limits.rate_max_per_s > 0)) bad("limits.rate_max_per_s", "must be > 0");
  if (!(p.pinv.det_threshold > 0) || p.pinv.mu_max < 0) bad("pinv", "need det_threshold > 0, mu_max >= 0");
  if (p.prediction_theta.size() != 0) {
    if (p.prediction_theta.size() != num_params)
      bad("prediction_theta", size_msg(num_params, p.prediction_theta.size()));
    if (!p.prediction_theta.allFinite() || (p.prediction_theta.array() < 0).any())
      bad("prediction_theta", "entries must be finite and >= 0");
  }
}

TaskSpaceLaw::TaskSpaceLaw(const model::Model& m, LawParams params, SubtaskParams subtasks)
    : model_(m), params_(std::move(params)), data_(m.make_data()) {
  validate(params_, m.dof(), m.task_dim(), m.num_params());
  if (params_.K_sampled_cap > 0) {
    nominal_ = m.with_params(params_.theta0);
    nominal_data_ = nominal_->make_data();
  }
  if (params_.discretization == Discretization::kImplicit) {
    // Evaluated every tick at the law's own state: share the law model's evaluation when it can.
    const VecP& tp = params_.prediction_theta.size() ? params_.prediction_theta : params_.theta0;
    const auto* basis = dynamic_cast<const model::BasisModel*>(&m);
    prediction_ = basis ? basis->with_params_sharing_bases(tp) : m.with_params(tp);
    prediction_data_ = prediction_->make_data();
  }
  if (subtasks.any()) {
    if (m.dof() <= m.task_dim()) bad("subtasks", "null-space sub-tasks need a redundant robot (dof > task_dim)");
    subtasks_ = NullSpaceSubtasks(m, std::move(subtasks));
  }
  const int n = m.dof(), x = m.task_dim(), p = m.num_params();
  if (params_.disturbance.w0.size() == 0) params_.disturbance.w0 = VecX::Zero(x);
  out_.tau = VecQ::Zero(n);
  out_.tau_raw = VecQ::Zero(n);
  out_.tau_law = VecQ::Zero(n);
  out_.s_next = VecQ::Zero(n);
  out_.f_hat = VecQ::Zero(n);
  out_.s = out_.v = out_.a = out_.psi = out_.K_applied = VecQ::Zero(n);
  out_.X = out_.Xdot = out_.e = out_.edot = out_.Js = out_.taubar = out_.delta = VecX::Zero(x);
  out_.theta_hat = params_.theta0;
  out_.u = VecP::Zero(p);
  reset();
}

void TaskSpaceLaw::reset() noexcept {
  theta_adaptive_ = params_.theta0;
  has_prev_ = false;
  tau_prev_ = VecQ::Zero(model_.dof());
  implicit_.reset();
}

// One tick of the law, in the order of its equations: (4.3) the reference and s, (4.5) / (2.15)
// the parameter estimate, (4.6)-(4.7) and (4.19) the sampled continuous law, the implicit step
// over the period (DISCRETE_TIME.md), then the actuator's limits.
const LawOutput& TaskSpaceLaw::step(const VecQ& q, const VecQ& qdot, const RemoteState& remote, double dt) noexcept {
  reference(q, qdot, remote);
  parameter_estimate(q, qdot, dt);
  continuous_torque(q, qdot, dt);
  implicit_torque(q, qdot, dt);
  limit(dt);
  return out_;
}

void TaskSpaceLaw::reference(const VecQ& q, const VecQ& qdot, const RemoteState& remote) noexcept {
  const int n = model_.dof();
  const LawParams& P = params_;
  LawOutput& o = out_;
  model_.compute_kinematics(data_, q, qdot);
  const MatXQ& J = data_.J;
  const MatXQ& Jdot = data_.Jdot;
  o.X = data_.h;
  o.Xdot.noalias() = J * qdot;
  o.e = remote.X - o.X;           // e_i = X_j(t - T_j) - X_i(t)
  o.edot = remote.Xdot - o.Xdot;  // uses the delayed remote velocity (SEED_NOTES 3)

  MatQX Jp, Jpdot;
  o.pinv = model::damped_pinv(J, Jdot, P.pinv, Jp, Jpdot);

  // r = lambda e (+ Xdot_ref when tracking); v = J^+ r + (I - J^+J) psi  (4.3 corrected)
  r_ = P.lambda * o.e;
  VecX rdot = P.lambda * o.edot;
  if (lambda_dot_ != 0.0) rdot += lambda_dot_ * o.e;
  if (P.velocity_feedforward) {
    r_ += remote.Xdot;
    if (remote.Xddot.size() == r_.size()) rdot += remote.Xddot;
  }
  o.v.noalias() = Jp * r_;
  o.a.noalias() = Jpdot * r_;
  o.a.noalias() += Jp * rdot;
  if (subtasks_.active()) {
    VecQ psi_dot;
    o.subtask = subtasks_.evaluate(model_, q, qdot, o.psi, psi_dot);
    // N = I - J^+ J, Ndot = -(d/dt J^+ J + J^+ Jdot)
    MatQ N = MatQ::Identity(n, n);
    N.noalias() -= Jp * J;
    VecX jpsi, jdpsi;
    jpsi.noalias() = J * o.psi;  // task_dim entries
    jdpsi.noalias() = Jdot * o.psi;
    o.v.noalias() += N * o.psi;
    o.a.noalias() += N * psi_dot;
    o.a.noalias() -= Jpdot * jpsi;
    o.a.noalias() -= Jp * jdpsi;
  }
  o.s = qdot - o.v;
}

void TaskSpaceLaw::parameter_estimate(const VecQ& q, const VecQ& qdot, double dt) noexcept {
  const LawParams& P = params_;
  LawOutput& o = out_;
  model_.compute_regressor(data_, q, qdot, o.v, o.a);
  const VecP yts = data_.Y.transpose() * o.s;
  if (P.kind == LawKind::kRobust) {
    if (P.robust.gamma > 0) {
      o.robust_layer = robust_parameter_term(yts, P.robust.gamma, P.robust.epsilon, o.u);
    } else {
      o.u.setZero(yts.size());
      o.robust_layer = LayerResult{true, yts.norm()};
    }
    o.theta_hat = P.theta0 + o.u;  // (4.5)
  } else {
    o.theta_hat = theta_adaptive_;
    o.u.setZero(yts.size());
    // (2.15) explicit Euler: the estimate used at tick k+1 integrates tick k's Y^T s.
    theta_adaptive_.array() -= dt * P.adaptive.gamma_diag.array() * yts.array();
  }
}

void TaskSpaceLaw::continuous_torque(const VecQ& q, const VecQ& qdot, double dt) noexcept {
  const LawParams& P = params_;
  LawOutput& o = out_;
  const MatXQ& J = data_.J;
  o.Js.noalias() = J * o.s;
  // (4.7) taubar = k_r(-lambda e + Xdot) - k_J edot   (feed-forward: -r instead of -lambda e)
  o.taubar = P.k_r * (o.Xdot - r_) - P.k_J * o.edot;

  if (nominal_) {
    nominal_->compute_dynamics(nominal_data_, q, qdot);
    o.K_applied = P.K.cwiseMin(P.K_sampled_cap / dt * nominal_data_.M.diagonal());
  } else {
    o.K_applied = P.K;
  }
  // (4.6) tau = Y Theta_hat - K s - J^T taubar at the sample: tau_raw, the continuous law the
  // proof of Thm 4.1 reasons about (operation order kept: explicit runs are bitwise the old ones).
  o.tau_raw.noalias() = data_.Y * o.theta_hat;
  o.tau_raw.array() -= o.K_applied.array() * o.s.array();
  o.tau_raw.noalias() -= J.transpose() * o.taubar;
  if (P.disturbance.enabled) {
    // (4.19) corrected: + J^T (-w^0 + delta), delta from (4.20), closing the loop as (4.21).
    o.disturbance_layer = disturbance_term(o.Js, P.disturbance.eta, P.disturbance.varepsilon, o.delta);
    const VecX w = o.delta - P.disturbance.w0;
    o.tau_raw.noalias() += J.transpose() * w;
  } else {
    o.delta.setZero(o.Js.size());
  }
}

void TaskSpaceLaw::implicit_torque(const VecQ& q, const VecQ& qdot, double dt) noexcept {
  const LawParams& P = params_;
  LawOutput& o = out_;
  const MatXQ& J = data_.J;
  o.implicit_fallback = false;
  if (prediction_) {
    // The law without u and delta, which the implicit step evaluates at the end of the period.
    const VecP& theta_base = P.kind == LawKind::kRobust ? P.theta0 : o.theta_hat;
    VecQ tau_base;
    tau_base.noalias() = data_.Y * theta_base;
    tau_base.array() -= o.K_applied.array() * o.s.array();
    tau_base.noalias() -= J.transpose() * o.taubar;
    if (P.disturbance.enabled) tau_base.noalias() -= J.transpose() * P.disturbance.w0;
    prediction_->compute_dynamics(prediction_data_, q, qdot);
    ImplicitStepInput in;
    in.h = dt;
    in.nominal = &prediction_data_;
    in.qdot = &qdot;
    in.s = &o.s;
    in.a = &o.a;
    in.Y = &data_.Y;
    in.J = &J;
    in.K = &o.K_applied;
    in.k_coupling = P.k_r + P.k_J;
    in.tau_base = &tau_base;
    in.robust = P.kind == LawKind::kRobust;
    in.gamma = P.robust.gamma;
    in.epsilon = P.robust.epsilon;
    in.disturbance = P.disturbance.enabled;
    in.eta = P.disturbance.eta;
    in.varepsilon = P.disturbance.varepsilon;
    in.observer_gain = P.observer_gain;
    o.implicit_fallback = !implicit_.solve(in, implicit_out_);
  }
  if (prediction_ && !o.implicit_fallback) {
    o.tau_law = implicit_out_.tau;
    o.s_next = implicit_out_.s_next;
    o.implicit_sweeps = implicit_out_.sweeps;
    o.f_hat = implicit_out_.f_hat;
    if (P.kind == LawKind::kRobust) {
      o.u = implicit_out_.u;
      o.theta_hat = P.theta0 + o.u;
      if (P.robust.gamma > 0) o.robust_layer = implicit_out_.robust_layer;
    }
    if (P.disturbance.enabled) {
      o.delta = implicit_out_.delta;
      o.disturbance_layer = implicit_out_.disturbance_layer;
    }
  } else {
    o.tau_law = o.tau_raw;
    o.s_next = o.s;
    o.implicit_sweeps = 0;
  }
}

void TaskSpaceLaw::limit(double dt) noexcept {
  LawOutput& o = out_;
  const VecQ tau_last = o.tau;  // previous tick's command (fixed capacity: no allocation)
  o.tau = o.tau_law;
  o.limits = apply_torque_limits(params_.limits, dt, has_prev_, tau_prev_, o.tau);
  if (prediction_) implicit_.applied(o.tau, dt);
  dt_last_ = dt;
  o.unmodelled_power = std::max(0.0, o.s.dot(o.tau - o.tau_raw));
  if (has_prev_ && tau_last.size() == o.tau.size()) o.unmodelled_power += 0.5 * std::abs(o.s.dot(o.tau - tau_last));
  has_prev_ = true;
}

}  // namespace teleop::control
