#include "teleop/control/implicit_step.hpp"

#include <cmath>

namespace teleop::control {

using model::VecP;
using model::VecQ;
using model::VecX;

namespace {
constexpr int kMaxSweeps = 50;
constexpr double kSweepTol = 1e-12;
}  // namespace

bool ImplicitStep::solve(const ImplicitStepInput& in, ImplicitStepOutput& out) noexcept {
  const model::Data& nom = *in.nominal;
  const VecQ& s = *in.s;
  const double h = in.h;
  const model::MatXQ& J = *in.J;

  // D = K + (k_r + k_J) J^T J; A = M0 + h B0; W = A + h D (symmetric positive definite when A is).
  D_.noalias() = in.k_coupling * (J.transpose() * J);
  D_.diagonal() += *in.K;

  // n0: the nominal non-control forces; the observer adds the residual f_hat it has seen.
  VecQ n0;
  n0.noalias() = nom.C * *in.qdot;
  n0 += nom.Bqdot;
  n0 += nom.Kq;
  n0 += nom.G;
  observe(in);
  have_pred_ = false;
  pending_ = false;
  A_ = nom.M;
  A_.noalias() += h * nom.B;
  W_ = A_;
  W_.noalias() += h * D_;
  const VecQ fr = f_hat_ - n0;
  out.f_hat = f_hat_;

  // Without u and delta: W z* = h (tau_base - n0 + f_hat) - h A a, z = s+ - s; W s* = W s + rhs.
  VecQ rhs = *in.tau_base;
  rhs += fr;
  VecQ Aa;
  Aa.noalias() = A_ * *in.a;
  rhs -= Aa;
  rhs *= h;
  VecQ Ws_star = rhs;
  Ws_star.noalias() += W_ * s;
  qdot_prev_ = *in.qdot;
  fr_prev_ = fr;
  // Warm start from the last period's terms: at 1 kHz they move little, so the sweeps below
  // start next to the solution.
  if (u_warm_.size() != in.Y->cols()) u_warm_.setZero(in.Y->cols());
  if (d_warm_.size() != J.rows()) d_warm_.setZero(J.rows());
  out.u = u_warm_;
  out.delta = d_warm_;
  out.sweeps = 0;
  const bool use_u = in.robust && in.gamma > 0.0;
  const bool use_d = in.disturbance && in.eta > 0.0;
  const bool layers = (!use_u || in.epsilon > 0.0) && (!use_d || in.varepsilon > 0.0);
  VecQ z;
  if ((use_u || use_d) && layers && solve_inside_layers(in, Ws_star, use_u, use_d, out)) {
    z = out.s_next - s;  // the usual case at 1 kHz: both terms linear, one n x n solve
  } else if (!solve_with_surfaces(in, rhs, use_u, use_d, z, out)) {
    return false;
  }
  pending_ = true;
  out.s_next = s + z;
  out.tau = *in.tau_base;
  out.tau.noalias() -= D_ * z;
  if (use_u) out.tau.noalias() += *in.Y * out.u;
  if (use_d) out.tau.noalias() += J.transpose() * out.delta;
  return true;
}

void ImplicitStep::observe(const ImplicitStepInput& in) noexcept {
  const auto n = in.s->size();
  if (f_hat_.size() != n) f_hat_.setZero(n);
  if (in.observer_gain > 0.0 && have_pred_ && qdot_prev_.size() == n) {
    // The force that would have explained how far the measured qdot landed from the last
    // period's prediction A (qdot+ - qdot) = h (tau_held + f_hat - n0), taken in at
    // observer_gain per period.
    VecQ miss;
    miss.noalias() = A_ * (*in.qdot - qdot_prev_);
    miss *= 1.0 / in.h;
    miss -= tau_prev_;
    miss -= fr_prev_;
    if (miss.allFinite()) f_hat_.noalias() += in.observer_gain * miss;
  }
}

bool ImplicitStep::solve_with_surfaces(const ImplicitStepInput& in, const VecQ& rhs, bool use_u, bool use_d, VecQ& z,
                                       ImplicitStepOutput& out) noexcept {
  const model::MatQP& Y = *in.Y;
  const model::MatXQ& J = *in.J;
  const double h = in.h;
  ldlt_.compute(W_);
  // A positive definite W is the premise of every solve below (a physically inconsistent
  // prediction model gives none).
  if (ldlt_.info() != Eigen::Success || !(ldlt_.vectorD().minCoeff() > 0.0) || !ldlt_.vectorD().allFinite())
    return false;
  z = ldlt_.solve(rhs);
  const VecQ s_star = *in.s + z;
  VecP sig_u_star(Y.cols());
  VecX sig_d_star(J.rows());
  sig_u_star.noalias() = Y.transpose() * s_star;
  sig_d_star.noalias() = J * s_star;
  out.robust_layer = LayerResult{sig_u_star.norm() <= in.epsilon, sig_u_star.norm()};
  out.disturbance_layer = LayerResult{sig_d_star.norm() <= in.varepsilon, sig_d_star.norm()};
  if (!use_u && !use_d) return true;
  // How each term moves the arguments within the step: G = h B^T W^-1 B.
  WinvY_ = ldlt_.solve(Y);
  WinvJt_ = ldlt_.solve(J.transpose());
  Guu_.noalias() = h * (Y.transpose() * WinvY_);
  Gud_.noalias() = h * (Y.transpose() * WinvJt_);
  Gdd_.noalias() = h * (J * WinvJt_);
  if (use_u) eig_u_.compute(Guu_);
  if (use_d) eig_d_.compute(Gdd_);
  sweep(in, sig_u_star, sig_d_star, use_u, use_d, out);
  u_warm_ = out.u;
  d_warm_ = out.delta;
  z.noalias() += h * (WinvY_ * out.u);
  z.noalias() += h * (WinvJt_ * out.delta);
  return true;
}

void ImplicitStep::sweep(const ImplicitStepInput& in, const VecP& sig_u_star, const VecX& sig_d_star, bool use_u,
                         bool use_d, ImplicitStepOutput& out) noexcept {
  // Block Gauss-Seidel between the two balls: each block is solved exactly, and the joint
  // problem is the minimisation of a convex function, so the sweeps converge. Convergence
  // is judged on the torque the two terms make together (Y u + J^T delta): with both
  // surfaces reached, sigma+ is unique but the split between u and delta need not be.
  const model::MatQP& Y = *in.Y;
  const model::MatXQ& J = *in.J;
  VecP sig_u(Y.cols());
  VecX sig_d(J.rows());
  VecQ f_prev = VecQ::Zero(Y.rows());
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    out.sweeps = sweep + 1;
    if (use_u) {
      VecP arg = sig_u_star;
      arg.noalias() += Gud_ * out.delta;
      const auto r = solve_ball_inclusion<model::kMaxParams>(eig_u_, arg, in.gamma, in.epsilon, out.u, sig_u);
      out.robust_layer = LayerResult{r.inside, sig_u.norm()};
    }
    if (use_d) {
      VecX arg = sig_d_star;
      arg.noalias() += Gud_.transpose() * out.u;
      const auto r = solve_ball_inclusion<model::kMaxTask>(eig_d_, arg, in.eta, in.varepsilon, out.delta, sig_d);
      out.disturbance_layer = LayerResult{r.inside, sig_d.norm()};
    }
    if (!(use_u && use_d)) break;  // one block: exact after one pass
    VecQ f;
    f.noalias() = Y * out.u;
    f.noalias() += J.transpose() * out.delta;
    const double change = (f - f_prev).norm();
    f_prev = f;
    if (change <= kSweepTol * (1.0 + f.norm())) break;
  }
}

bool ImplicitStep::solve_inside_layers(const ImplicitStepInput& in, const VecQ& Ws_star, bool use_u, bool use_d,
                                       ImplicitStepOutput& out) noexcept {
  // Inside both layers the terms are linear, u = -gamma/eps Y^T s+, delta = -eta/veps J s+, and
  // (W + h gamma/eps Y Y^T + h eta/veps J^T J) s+ = W s*: the whole step is one solve. It is the
  // inclusion's unique solution when s+ lands inside both layers; otherwise the sweeps decide.
  const model::MatQP& Y = *in.Y;
  const model::MatXQ& J = *in.J;
  const double h = in.h;
  Wl_ = W_;
  if (use_u) Wl_.noalias() += (h * in.gamma / in.epsilon) * (Y * Y.transpose());
  if (use_d) Wl_.noalias() += (h * in.eta / in.varepsilon) * (J.transpose() * J);
  ldlt_l_.compute(Wl_);
  if (ldlt_l_.info() != Eigen::Success || !(ldlt_l_.vectorD().minCoeff() > 0.0)) return false;
  const VecQ x = ldlt_l_.solve(Ws_star);
  VecP su;
  VecX sd;
  su.noalias() = Y.transpose() * x;
  sd.noalias() = J * x;
  const double nu = su.norm(), nd = sd.norm();
  if (!x.allFinite() || (use_u && nu > in.epsilon) || (use_d && nd > in.varepsilon)) return false;
  if (use_u) {
    out.u = (-in.gamma / in.epsilon) * su;
    out.robust_layer = LayerResult{true, nu};
  }
  if (use_d) {
    out.delta = (-in.eta / in.varepsilon) * sd;
    out.disturbance_layer = LayerResult{true, nd};
  }
  out.s_next = x;
  out.sweeps = 0;
  u_warm_ = out.u;
  d_warm_ = out.delta;
  return true;
}

void ImplicitStep::applied(const VecQ& tau, double h) noexcept {
  (void)h;  // the prediction is compared in force units at the next solve (A (qdot+ - qdot) / h)
  if (!pending_ || tau.size() != fr_prev_.size() || !tau.allFinite()) return;
  tau_prev_ = tau;
  have_pred_ = true;
}

}  // namespace teleop::control
