#include "teleop/sim/emulators/pneumatic_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace teleop::sim::emulators {

namespace {
constexpr double kSubstep = 1e-3;
}

PneumaticPlant::PneumaticPlant(PneumaticPlantConfig cfg) : cfg_(cfg) {
  if (cfg_.segments < 1 || cfg_.segments > 6) throw std::invalid_argument("plant: segments must be 1..6");
  if (!(cfg_.pressure_tau_s > 0) || !(cfg_.curvature_tau_s > 0) || cfg_.dead_time_s < 0)
    throw std::invalid_argument("plant: time constants must be > 0 and dead time >= 0");
  delay_steps_ = static_cast<std::size_t>(std::lround(cfg_.dead_time_s / kSubstep));
  reset();
}

void PneumaticPlant::reset() noexcept {
  const auto n = static_cast<std::size_t>(cfg_.segments);
  theta_.assign(n, 0.0);
  theta_dot_.assign(n, 0.0);
  play_.assign(n, 0.0);
  pressure_.assign(2 * n, 0.0);
  history_.assign((delay_steps_ + 1) * n, {0, 0});
  history_at_ = 0;
  carry_s_ = 0;
}

double PneumaticPlant::steady_torque(double signed_duty) const noexcept {
  const double u = std::clamp(std::abs(signed_duty), 0.0, 1.0);
  const double s = cfg_.valve_shape;
  const double frac = (1.0 - std::exp(-s * u)) / (1.0 - std::exp(-s));
  return signed_duty >= 0 ? cfg_.torque_a_nm * frac : -cfg_.torque_b_nm * frac;
}

void PneumaticPlant::substep(double h, std::span<const std::uint16_t> duty) {
  const auto n = static_cast<std::size_t>(cfg_.segments);
  const std::size_t slots = delay_steps_ + 1;
  // Write the newest duties, read the ones from dead_time ago.
  for (std::size_t i = 0; i < n; ++i) {
    history_[history_at_ * n + i] = {duty.size() > 2 * i ? duty[2 * i] : std::uint16_t{0},
                                     duty.size() > 2 * i + 1 ? duty[2 * i + 1] : std::uint16_t{0}};
  }
  const std::size_t read_at = (history_at_ + 1) % slots;  // oldest slot = dead_time ago
  const double s = cfg_.valve_shape;
  const double norm = 1.0 - std::exp(-s);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& d = history_[read_at * n + i];
    double torque = 0;
    for (int c = 0; c < 2; ++c) {
      const double u = std::clamp(d[static_cast<std::size_t>(c)] / 10000.0, 0.0, 1.0);
      const double target = cfg_.supply_kpa * (1.0 - std::exp(-s * u)) / norm;
      double& p = pressure_[2 * i + static_cast<std::size_t>(c)];
      p += (target - p) * (1.0 - std::exp(-h / cfg_.pressure_tau_s));
      const double gain = c == 0 ? cfg_.torque_a_nm : -cfg_.torque_b_nm;
      torque += gain * p / cfg_.supply_kpa;
    }
    // Play operator: the equilibrium only moves once the demand leaves a band of +-h.
    const double demand = torque / cfg_.stiffness;
    play_[i] = std::clamp(play_[i], demand - cfg_.hysteresis_rad, demand + cfg_.hysteresis_rad);
    const double before = theta_[i];
    theta_[i] += (play_[i] - theta_[i]) * (1.0 - std::exp(-h / cfg_.curvature_tau_s));
    theta_dot_[i] = (theta_[i] - before) / h;
  }
  history_at_ = (history_at_ + 1) % slots;
}

void PneumaticPlant::step(double dt, std::span<const std::uint16_t> channel_duty) {
  carry_s_ += dt;
  while (carry_s_ >= kSubstep * 0.999) {
    substep(kSubstep, channel_duty);
    carry_s_ -= kSubstep;
  }
}

}  // namespace teleop::sim::emulators
