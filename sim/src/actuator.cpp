#include "teleop/sim/actuator.hpp"

#include <algorithm>

namespace teleop::sim {

Actuator::Actuator(const ActuatorParams& p, int dof, double control_dt) : p_(p) {
  const auto ticks = static_cast<std::size_t>(std::lround(std::max(0.0, p.dead_time_s) / control_dt));
  fifo_.assign(ticks, model::VecQ::Zero(dof));
  delayed_ = model::VecQ::Zero(dof);
  out_ = model::VecQ::Zero(dof);
}

void Actuator::command(const model::VecQ& tau_cmd) noexcept {
  if (!p_.enabled) {
    delayed_ = tau_cmd;
    out_ = tau_cmd;
    return;
  }
  if (fifo_.empty()) {
    delayed_ = tau_cmd;
    return;
  }
  delayed_ = fifo_[head_];
  fifo_[head_] = tau_cmd;
  head_ = (head_ + 1) % fifo_.size();
}

const model::VecQ& Actuator::advance(double h) noexcept {
  if (!p_.enabled) return out_;
  model::VecQ target = delayed_;
  if (p_.time_constant_s > 0) {
    const double alpha = 1.0 - std::exp(-h / p_.time_constant_s);  // exact lag step for a held input
    target = out_ + alpha * (delayed_ - out_);
  }
  if (std::isfinite(p_.rate_limit_per_s)) {
    const double step = p_.rate_limit_per_s * h;
    for (Eigen::Index j = 0; j < target.size(); ++j) target[j] = std::clamp(target[j], out_[j] - step, out_[j] + step);
  }
  out_ = target;
  return out_;
}

}  // namespace teleop::sim
