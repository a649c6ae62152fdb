// The local terms of the storage functions V_1 (4.11) and V_2 (4.17) that one side
// (leader r or follower s) computes from its own signals, small enough (9 doubles) to
// travel with its state message. The peer assembles the full V from both sides' terms
// for the same instant plus the cross term (storage_assembler.hpp).
//
// Side i, with r_i = J_i s_i and F_in the external force entering side i's dynamics
// with a + sign (leader: +J_r^T F_h, follower: -J_s^T F_e, so F_in = F_h resp. -F_e):
//   kinetic  = 1/2 s_i^T M_i s_i
//   coupling = 1/2 lambda k_J e_i^T e_i
//   weighted = lambda k_p int_{t-Tbar_i}^t (sigma - t + Tbar_i) |Xdot_i|^2 dsigma
//   plain    = 1/2 k_J int_{t-T_i}^t |Xdot_i|^2 dsigma
//   port     = int_0^t F_in^T r_i dsigma            (V_2 = V_1 - port_r - port_s)
//   zqz      = side i's part of z^T Q z (Q as in rtsbt_params.hpp); z2 = its part of ||z||^2
//   unmodelled = power the proof's closed loop does not contain, reported by the controller:
//                1/2 |s_k^T (tau_k - tau_{k-1})|          (torque held over a tick: zero-order hold)
//              + max(0, s_k^T (tau_applied,k - tau_law,k)) (torque/rate limits changed the law's torque)
//   measurement = how far kinetic can be off because qdot is measured with noise n, sigma = sqrt(E|n|^2)
//                 (hardware: the estimator's, bridge/configuration_estimator.hpp; simulation: 0):
//                 |1/2 (s+n)^T M (s+n) - 1/2 s^T M s| <= |M s| |n| + 1/2 lambda_max(M) |n|^2, with
//                 |n| <= 3 sigma: 3 sigma |M s| + 4.5 lambda_max(M) sigma^2 (lambda_max bounded by
//                 Gershgorin's row sums). The dissipation check adds it at both window ends.
// Tbar_i / T_i: the delay side i's own state suffers on its way to the peer (the follower's
// X_s travels with T_s). The k_J window must equal the actual delay T_i for (4.16) to cancel;
// with the playout buffer T_i = Tbar_i, which is the default.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "teleop/model/types.hpp"
#include "teleop/monitor/rtsbt_params.hpp"
#include "teleop/monitor/windowed_integral.hpp"

namespace teleop::monitor {

enum class Side : std::uint8_t { kLeader, kFollower };

struct LocalTerms {
  double kinetic = 0.0;
  double coupling = 0.0;
  double weighted = 0.0;
  double plain = 0.0;
  double port = 0.0;
  double zqz = 0.0;
  double z2 = 0.0;
  double unmodelled = 0.0;
  double measurement = 0.0;

  static constexpr std::size_t kPacked = 9;
  // This side's part of V_1 without the cross term.
  [[nodiscard]] double v1_local() const noexcept { return kinetic + coupling + weighted + plain; }
  [[nodiscard]] std::array<double, kPacked> pack() const noexcept {
    return {kinetic, coupling, weighted, plain, port, zqz, z2, unmodelled, measurement};
  }
  [[nodiscard]] static LocalTerms unpack(const std::array<double, kPacked>& a) noexcept {
    return LocalTerms{a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8]};
  }
  [[nodiscard]] bool finite() const noexcept {
    for (double v : pack()) {
      if (!std::isfinite(v)) return false;
    }
    return true;
  }
};

// What a side's controller already has at one tick (references: nothing is copied).
struct SideSignals {
  const model::VecQ& s;              // sliding signal s_i (4.3)
  const model::MatQ& mass;           // M_i (truth in simulation, nominal Theta^0 on hardware)
  const model::MatQ& damping;        // K_i (+ B for the follower): the s-block of Q
  const model::VecX& e;              // e_i
  const model::VecX& edot;           // edot_i
  const model::VecX& xdot;           // Xdot_i
  const model::VecX& r;              // r_i = J_i s_i
  const model::VecX& f_in;           // external force entering with + sign (see above); zero if none
  double unmodelled_power = 0.0;     // optional, W (see the header comment)
  const model::VecQ* tau = nullptr;  // the command applied this tick (chatter check); null: not checked
  const model::VecQ* q = nullptr;    // the measured q this tick (frozen-measurement check); null: not checked
  double qdot_noise_std = 0.0;       // sigma of the measured qdot's error, sqrt(E|n|^2) (rad/s); 0: exact
};

// 3 sigma |M s| + 4.5 lambda_max(M) sigma^2 (see "measurement" above); 0 for sigma = 0.
[[nodiscard]] inline double measurement_allowance(const model::MatQ& mass, const model::VecQ& s,
                                                  double sigma) noexcept {
  if (!(sigma > 0.0)) return 0.0;
  double lambda_max = 0.0;  // Gershgorin: every eigenvalue lies below the largest absolute row sum
  for (Eigen::Index i = 0; i < mass.rows(); ++i) lambda_max = std::max(lambda_max, mass.row(i).cwiseAbs().sum());
  return 3.0 * sigma * (mass * s).norm() + 4.5 * lambda_max * sigma * sigma;
}

class SideStorage {
 public:
  // period_s: the tick of this side; histories sized for max_delay_s (>= any Tbar_i used).
  SideStorage(Side side, const RtsbtParams& p, double period_s, double max_delay_s)
      : side_(side),
        p_(p),
        weighted_(own_tbar(), static_cast<std::size_t>(std::ceil(max_delay_s / period_s)) + 8),
        plain_(own_tbar(), static_cast<std::size_t>(std::ceil(max_delay_s / period_s)) + 8) {}

  // New lambda (scheduler) or delays; the k_J window can differ from Tbar_i when the
  // actual delay is known to be smaller (no playout buffer).
  void set_params(const RtsbtParams& p) noexcept {
    p_ = p;
    weighted_.set_window(own_tbar());
    plain_.set_window(own_tbar());
  }
  void set_actual_delay(double t_i) noexcept { plain_.set_window(t_i); }

  [[nodiscard]] const LocalTerms& step(double t, const SideSignals& in) noexcept {
    const double xd2 = in.xdot.squaredNorm();
    weighted_.push(t, xd2);
    plain_.push(t, xd2);
    const double power = in.f_in.size() == in.r.size() ? in.f_in.dot(in.r) : 0.0;
    if (have_prev_) terms_.port += 0.5 * (t - t_prev_) * (power + power_prev_);
    power_prev_ = power;
    t_prev_ = t;
    have_prev_ = true;
    const double lam = p_.lambda;
    terms_.kinetic = 0.5 * in.s.dot(in.mass * in.s);
    terms_.coupling = 0.5 * lam * p_.k_J * in.e.squaredNorm();
    terms_.weighted = lam * p_.k_p * weighted_.weighted();
    terms_.plain = 0.5 * p_.k_J * plain_.plain();
    terms_.zqz = in.s.dot(in.damping * in.s) + lam * lam * p_.k_p * in.e.squaredNorm() +
                 0.5 * p_.k_J * in.edot.squaredNorm() + p_.k_p * (1.0 - lam * p_.tbar()) * xd2;
    terms_.z2 = in.s.squaredNorm() + in.e.squaredNorm() + in.edot.squaredNorm() + xd2;
    terms_.unmodelled = in.unmodelled_power;
    terms_.measurement = measurement_allowance(in.mass, in.s, in.qdot_noise_std);
    return terms_;
  }

  [[nodiscard]] const LocalTerms& terms() const noexcept { return terms_; }
  [[nodiscard]] Side side() const noexcept { return side_; }
  [[nodiscard]] bool history_truncated() const noexcept { return weighted_.truncated() || plain_.truncated(); }

 private:
  [[nodiscard]] double own_tbar() const noexcept { return side_ == Side::kFollower ? p_.tbar_s : p_.tbar_r; }

  Side side_;
  RtsbtParams p_;
  WindowedIntegral weighted_, plain_;
  LocalTerms terms_;
  double t_prev_ = 0.0, power_prev_ = 0.0;
  bool have_prev_ = false;
};

}  // namespace teleop::monitor
