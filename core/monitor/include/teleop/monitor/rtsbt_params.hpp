// The RTSBT constants the storage functions and their checks need (Ch. 4.3), and the
// quantities of the proof of Theorem 4.1 derived from them (lambda_min(Q), the bounds).
#pragma once

#include <algorithm>
#include <cmath>

namespace teleop::monitor {

struct RtsbtParams {
  double lambda = 1.0;   // lambda (4.3)
  double k_p = 1.0;      // k_p = k_r (4.7)
  double k_J = 0.1;      // k_J (4.7)
  double tbar_s = 0.0;   // Tbar_s: bound of T_s (follower -> leader)
  double tbar_r = 0.0;   // Tbar_r: bound of T_r (leader -> follower)
  double xi = 0.0;       // xi = sum eps_i gamma_i / 4 (+ vareps_i eta_i / 4 with disturbance rejection)
  double k_s_min = 1.0;  // lambda_min(K_s + B) (B >= 0, so lambda_min(K_s) is a safe value)
  double k_r_min = 1.0;  // lambda_min(K_r)
  double mu_e = 0.0;     // ||F_e|| <= mu_e (Cor. 4.1.2); 0: no non-passive force allowance
  double mu_h = 0.0;     // ||F_h|| <= mu_h

  [[nodiscard]] double tbar() const noexcept { return tbar_s + tbar_r; }
};

// lambda_min(Q), Q = diag(K_s + B, K_r, lambda^2 k_p, lambda^2 k_p, k_J/2, k_J/2, k_p(1 - lambda Tbar), ...).
// Re-derived from the proof of Thm 4.1 (the text differs in three places):
//  - s^T J^T k_p J s = k_p |Xdot - lambda e|^2 gives lambda^2 k_p (printed lambda^2);
//  - (4.16) ends in -1/2 edot_i^T k_J edot_i, the next line drops the 1/2 (printed k_J);
//  - the Xdot entry is k_p(1 - lambda Tbar) (lambda_min printed with k_p(lambda Tbar - 1)).
// Negative when lambda Tbar >= 1: Q is then indefinite and no bound exists.
[[nodiscard]] inline double q_lambda_min(const RtsbtParams& p) noexcept {
  return std::min(
      {p.k_s_min, p.k_r_min, p.lambda * p.lambda * p.k_p, 0.5 * p.k_J, p.k_p * (1.0 - p.lambda * p.tbar())});
}

// k_mu of Cor. 4.1.2 as printed, (1 + lambda^2) sqrt(mu_e^2 + mu_h^2). The Cauchy-Schwarz step
// only needs sqrt(1 + lambda^2); the printed factor is larger, so the bound stays valid (looser).
[[nodiscard]] inline double k_mu(const RtsbtParams& p) noexcept {
  return (1.0 + p.lambda * p.lambda) * std::sqrt(p.mu_e * p.mu_e + p.mu_h * p.mu_h);
}

// Radius outside which dV_1/dt < 0 is guaranteed: the positive root of
// lambda_min r^2 - k_mu r - xi = 0 (Thm 4.1: k_mu = 0 gives sqrt(xi / lambda_min(Q))).
// The text prints -k_mu in front of the root, which would shrink the ball when forces
// grow; the root of the inequality is with +k_mu. Infinity when lambda_min(Q) <= 0.
[[nodiscard]] inline double ultimate_bound_radius(const RtsbtParams& p) noexcept {
  const double lm = q_lambda_min(p);
  if (lm <= 0.0) return INFINITY;
  const double km = k_mu(p);
  return (km + std::sqrt(km * km + 4.0 * lm * p.xi)) / (2.0 * lm);
}

}  // namespace teleop::monitor
