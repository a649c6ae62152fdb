// How noisy the alpha-beta tracker's velocity is, estimated online from its residuals, for the
// monitors' measurement allowance (monitor/storage_terms.hpp, "measurement").
//
// Per coordinate, with white measurement noise w (variance sigma_m^2) and a trajectory the tracker
// follows, the errors (position e, velocity u = e_v dt) obey x_k = A x_{k-1} + b w_k,
//   A = [[1 - alpha, 1 - alpha], [-beta, 1 - beta]], b = [alpha, beta],
// with the steady covariance (Kalata 1984, per sigma_m^2)
//   P11 = (2 alpha^2 + 2 beta - 3 alpha beta) / D, P12 = beta (2 alpha - beta) / D, P22 = 2 beta^2 / D,
//   D = alpha (4 - 2 alpha - beta).
// The residual r_k = w_k - c x_{k-1} (c = [1, 1]) also carries the tracker's lag on a moving arm
// (a bias of about a dt^2 / beta); its first difference removes that slowly varying part:
//   dr_k = w_k - (1 + alpha + beta) w_{k-1} - c (A - I) x_{k-2},
//   var(dr) / sigma_m^2 = 1 + (1 + alpha + beta)^2 + g P g^T, g = c (A - I) = [-(alpha + beta), 1 - alpha - beta].
// So var(e_v) = P22 / (var(dr) / sigma_m^2) * E[dr^2] / dt^2, with E[dr^2] / dt^2 averaged over a
// window of noise_window_s (exponentially; a plain mean over the first frames). Summed over the
// coordinates this is E|n|^2 of the velocity's noise n. It leaves out the lag itself: a smooth,
// slowly varying error, not noise (docs/hil.md). Fixed-capacity; update() does not allocate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "teleop/model/types.hpp"

namespace teleop::bridge {

// P22 / (var(dr) / sigma_m^2) of the header comment; alpha in (0, 1], beta in (0, 4 - 2 alpha).
[[nodiscard]] inline double alpha_beta_velocity_gain(double alpha, double beta) noexcept {
  const double d = alpha * (4.0 - 2.0 * alpha - beta);
  const double p11 = (2.0 * alpha * alpha + 2.0 * beta - 3.0 * alpha * beta) / d;
  const double p12 = beta * (2.0 * alpha - beta) / d;
  const double p22 = 2.0 * beta * beta / d;
  const double g0 = -(alpha + beta), g1 = 1.0 - alpha - beta;
  const double var_dr =
      1.0 + (1.0 + alpha + beta) * (1.0 + alpha + beta) + g0 * g0 * p11 + 2.0 * g0 * g1 * p12 + g1 * g1 * p22;
  return p22 / var_dr;
}

class VelocityNoise {
 public:
  VelocityNoise(double alpha, double beta, double window_s) noexcept
      : gain_(alpha_beta_velocity_gain(alpha, beta)), window_s_(window_s) {}

  // The residuals of one tracker update, dt after the previous frame (consecutive frames only).
  void update(const model::VecQ& residual, double dt) noexcept {
    if (have_ && residual.size() == prev_.size() && dt > 0.0) {
      const double x = (residual - prev_).squaredNorm() / (dt * dt);
      ++n_;
      const double w = std::max(dt / window_s_, 1.0 / static_cast<double>(n_));
      mean_ += w * (x - mean_);
    }
    prev_ = residual;
    have_ = true;
  }
  // The next residual does not follow this one (a restart, a rejected or missing frame).
  void break_sequence() noexcept { have_ = false; }

  // sqrt(E|n|^2) of the velocity estimate (rad/s); 0 before the first pair of residuals.
  [[nodiscard]] double std_dev() const noexcept { return std::sqrt(gain_ * mean_); }
  [[nodiscard]] std::uint64_t pairs() const noexcept { return n_; }
  [[nodiscard]] double gain() const noexcept { return gain_; }

 private:
  double gain_;
  double window_s_;
  model::VecQ prev_;
  double mean_ = 0.0;
  std::uint64_t n_ = 0;
  bool have_ = false;
};

}  // namespace teleop::bridge
