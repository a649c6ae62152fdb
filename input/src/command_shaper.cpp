#include "teleop/input/command_shaper.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace teleop::input {

using model::VecX;

const char* to_string(DeviceState s) noexcept {
  switch (s) {
    case DeviceState::idle:
      return "idle";
    case DeviceState::engaged:
      return "engaged";
    case DeviceState::lost:
      return "lost";
  }
  return "?";
}

CommandShaper::CommandShaper(const ShaperConfig& cfg, const VecX& X0) : cfg_(cfg) {
  const int n = cfg.task_dim;
  if (n < 1 || n > model::kMaxTask || X0.size() != n)
    throw std::invalid_argument("wrong argument size: expected task_dim " + std::to_string(n) + ", got X0 of " +
                                std::to_string(X0.size()));
  if (cfg.workspace_min.size() != n || cfg.workspace_max.size() != n)
    throw std::invalid_argument("workspace box: expected " + std::to_string(n) + " entries");
  target_ = X0.cwiseMax(cfg.workspace_min).cwiseMin(cfg.workspace_max);
  force_ = VecX::Zero(n);
  rate_ = VecX::Zero(n);
  goal_ = target_;
}

double CommandShaper::deflection(int task_axis) const noexcept {
  const AxisRoute& r = cfg_.routes[static_cast<std::size_t>(task_axis)];
  if (r.slot < 0 || r.slot >= kMaxAxes) return 0.0;
  const double a = std::clamp(static_cast<double>(last_.axes[r.slot]) * r.sign, -1.0, 1.0);
  const double m = std::abs(a);
  if (m <= cfg_.dead_band) return 0.0;
  // Rescaled past the band so the command starts from zero at its edge (no step).
  return std::copysign((m - cfg_.dead_band) / (1.0 - cfg_.dead_band), a);
}

// The clutch of a pointing device: the goal moves by the position's displacement between two
// engaged samples (so engaging anywhere on the page starts from the held target, no jump), is
// kept in the box (pushing back moves it at once), and the target chases it at rate_max.
void CommandShaper::follow_position(const DeviceSample* fresh, bool was_engaged, double dt) noexcept {
  const int n = cfg_.task_dim;
  if (state_ != DeviceState::engaged) {
    goal_ = target_;
    rate_.setZero();
    return;
  }
  if (fresh != nullptr && was_engaged)  // a reconnect is a loss: not engaged here
    for (int i = 0; i < n && i < kMaxPosition; ++i) goal_[i] += fresh->position[i] - last_.position[i];
  goal_ = goal_.cwiseMax(cfg_.workspace_min).cwiseMin(cfg_.workspace_max);
  rate_ = (goal_ - target_) / dt;
}

void CommandShaper::update(const DeviceSample* fresh, double dt) noexcept {
  // A loss and a reconnect both between two ticks leave only the newer sample in the slot;
  // the connection count still shows it, and it is handled as a loss.
  const bool reconnected = fresh != nullptr && have_sample_ && fresh->connection != last_.connection;
  const bool was_engaged = state_ == DeviceState::engaged;
  const DeviceSample& now = fresh != nullptr ? *fresh : last_;
  if (fresh != nullptr) {
    have_sample_ = true;
    silence_s_ = 0.0;
  } else {
    silence_s_ += dt;
  }
  const bool alive = have_sample_ && now.connected && !reconnected && silence_s_ <= cfg_.silence_timeout_s;
  const bool pressed = (now.buttons >> cfg_.engage_bit) & 1u;
  DeviceState next = DeviceState::lost;
  if (alive) {
    // After a loss the button must be seen released first: a device that comes back with
    // the button held (or stuck) does not engage by itself.
    if (!pressed) armed_ = true;
    next = armed_ && pressed ? DeviceState::engaged : DeviceState::idle;
  } else {
    armed_ = false;
  }
  if (next == DeviceState::lost && state_ != DeviceState::lost) ++losses_;
  if (next == DeviceState::engaged && state_ != DeviceState::engaged) ++engagements_;
  state_ = next;
  const bool engaged = state_ == DeviceState::engaged;
  if (engaged) engaged_s_ += dt;

  const int n = cfg_.task_dim;
  if (cfg_.absolute) follow_position(fresh, was_engaged, dt);  // before last_ moves on: it needs the step
  if (fresh != nullptr) last_ = *fresh;
  if (!cfg_.absolute)
    for (int i = 0; i < n; ++i) rate_[i] = engaged ? cfg_.scale * deflection(i) : 0.0;
  if (cfg_.kind == CommandKind::target) {
    // Rate limit on the target's speed, then the workspace box: the target is continuous,
    // so the operator's spring force never steps (re-engaging starts from where it held).
    const double speed = rate_.norm();
    if (speed > cfg_.rate_max) rate_ *= cfg_.rate_max / speed;
    target_ = (target_ + rate_ * dt).cwiseMax(cfg_.workspace_min).cwiseMin(cfg_.workspace_max);
  } else {
    // The force slews toward the command at rate_max N/s, to zero when not engaged.
    VecX step = rate_ - force_;
    const double norm = step.norm(), max_step = cfg_.rate_max * dt;
    if (norm > max_step) step *= max_step / norm;
    force_ += step;
  }
  const double w_step = dt / cfg_.blend_s;
  hold_weight_ = engaged ? std::max(0.0, hold_weight_ - w_step) : std::min(1.0, hold_weight_ + w_step);
}

}  // namespace teleop::input
