// Lambda scheduler: keeps lambda * Tbar_measured < 1 - margin (the premise of Thm 4.1)
// when the delay the playout buffer must cover grows, and restores the nominal lambda
// when it shrinks. lambda moves with bounded rate and bounded acceleration, so
// lambda_dot is continuous and a_i = d/dt(J^+ lambda e_i) has no jumps: the commanded
// torque has no steps. Decreases may be faster than increases (safety first).
// A hysteresis band keeps lambda still while the measured delays wander by a fraction of a
// millisecond (as every real link's do): lowered, lambda goes to (1 - margin - hysteresis) /
// Tbar and stays there until Tbar grows past (1 - margin) / lambda; raised only when the
// allowed lambda exceeds the present one by the band. Without it, a node's lambda never
// settled and its dissipation checks (valid only at constant lambda) were skipped most of the time.
#pragma once

#include <algorithm>
#include <cmath>

namespace teleop::monitor {

struct LambdaSchedulerConfig {
  double lambda_nominal = 1.0;
  double lambda_min = 0.05;
  double margin = 0.05;      // keep lambda Tbar <= 1 - margin
  double hysteresis = 0.02;  // band in lambda Tbar (see the header); 0 = track the margin exactly
  double rate_down = 2.0;    // max |lambda_dot| while decreasing, 1/s^2
  double rate_up = 0.2;      // max lambda_dot while increasing
  double accel = 10.0;       // max |lambda_ddot|, 1/s^3
};

struct LambdaState {
  double lambda = 0.0;
  double lambda_dot = 0.0;
  double target = 0.0;
  double tbar_allowed = 0.0;  // (1 - margin) / lambda: the largest Tbar safe with the current lambda
  bool premise_ok = true;     // lambda * tbar_required < 1 right now
  bool settled = true;        // lambda at target and at rest (dissipation checks valid)
};

class LambdaScheduler {
 public:
  explicit LambdaScheduler(const LambdaSchedulerConfig& cfg) : cfg_(cfg) {
    st_.lambda = st_.target = cfg.lambda_nominal;
    st_.tbar_allowed = (1.0 - cfg.margin) / cfg.lambda_nominal;
  }

  // tbar_required: Tbar_s + Tbar_r the playout buffers need now (measured delays plus
  // their margin). factor in (0, 1]: a further reduction the supervisor asks for.
  const LambdaState& step(double dt, double tbar_required, double factor = 1.0) noexcept {
    const double cap = cfg_.lambda_nominal * std::clamp(factor, 0.0, 1.0);
    const double low = 1.0 - cfg_.margin - cfg_.hysteresis;  // where a lowered lambda goes
    double allowed = cap;                                    // the largest lambda to aim for now
    if (tbar_required > 0.0) allowed = std::min(allowed, low / tbar_required);
    allowed = std::max(allowed, cfg_.lambda_min);
    double target = st_.target;
    const bool too_high = target > cap || (tbar_required > 0.0 && target * tbar_required > 1.0 - cfg_.margin);
    const bool room = allowed > target * (1.0 + cfg_.hysteresis) || (allowed >= cap && target < cap);
    if (too_high || room) target = allowed;
    target = std::max(std::min(target, cap), cfg_.lambda_min);
    st_.target = target;
    const double err = target - st_.lambda;
    const double vmax = err < 0.0 ? cfg_.rate_down : cfg_.rate_up;
    // Largest speed that still stops at the target when the speed can only shrink by
    // accel*dt per tick: v^2 / (2 accel) + v dt / 2 = |err| (discrete braking distance).
    const double a = cfg_.accel;
    const double v_stop = a * (-0.5 * dt + std::sqrt(0.25 * dt * dt + 2.0 * std::abs(err) / a));
    const double v_des = std::copysign(std::min(vmax, v_stop), err);
    const double dv = std::clamp(v_des - st_.lambda_dot, -cfg_.accel * dt, cfg_.accel * dt);
    st_.lambda_dot += dv;
    double next = st_.lambda + st_.lambda_dot * dt;
    if ((err > 0.0 && next > target) || (err < 0.0 && next < target) ||
        (std::abs(err) <= cfg_.accel * dt * dt && std::abs(st_.lambda_dot) <= cfg_.accel * dt)) {
      next = target;
      st_.lambda_dot = 0.0;
    }
    st_.lambda = next;
    st_.tbar_allowed = (1.0 - cfg_.margin) / st_.lambda;
    st_.premise_ok = st_.lambda * tbar_required < 1.0;
    st_.settled = st_.lambda == target && st_.lambda_dot == 0.0;
    return st_;
  }

  [[nodiscard]] const LambdaState& state() const noexcept { return st_; }

 private:
  LambdaSchedulerConfig cfg_;
  LambdaState st_;
};

}  // namespace teleop::monitor
