#include "teleop/emulators/pneumatic_plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace teleop::emulators {

namespace {
constexpr double kSubstep = 1e-3;

PneumaticValvesConfig valves_config(const PneumaticPlantConfig& c) {
  PneumaticValvesConfig v;
  v.segments = c.segments;
  v.supply_kpa = c.supply_kpa;
  v.dead_time_s = c.dead_time_s;
  v.pressure_tau_s = c.pressure_tau_s;
  v.valve_shape = c.valve_shape;
  v.torque_a_nm = c.torque_a_nm;
  v.torque_b_nm = c.torque_b_nm;
  return v;  // the stand-in's hysteresis acts on the curvature, not on the torque
}
}  // namespace

PneumaticPlant::PneumaticPlant(PneumaticPlantConfig cfg) : cfg_(cfg), valves_(valves_config(cfg)) {
  if (!(cfg_.curvature_tau_s > 0)) throw std::invalid_argument("plant: time constants must be > 0 and dead time >= 0");
  reset();
}

void PneumaticPlant::reset() noexcept {
  const auto n = static_cast<std::size_t>(cfg_.segments);
  theta_.assign(n, 0.0);
  theta_dot_.assign(n, 0.0);
  play_.assign(n, 0.0);
  valves_.reset(kSubstep);
  carry_s_ = 0;
}

void PneumaticPlant::substep(double h, std::span<const std::uint16_t> duty) {
  valves_.substep(h, duty);
  for (std::size_t i = 0; i < theta_.size(); ++i) {
    // Play operator: the equilibrium only moves once the demand leaves a band of +-h.
    const double demand = valves_.torque_nm()[i] / cfg_.stiffness;
    play_[i] = std::clamp(play_[i], demand - cfg_.hysteresis_rad, demand + cfg_.hysteresis_rad);
    const double before = theta_[i];
    theta_[i] += (play_[i] - theta_[i]) * (1.0 - std::exp(-h / cfg_.curvature_tau_s));
    theta_dot_[i] = (theta_[i] - before) / h;
  }
}

void PneumaticPlant::step(double dt, std::span<const std::uint16_t> channel_duty) {
  carry_s_ += dt;
  while (carry_s_ >= kSubstep * 0.999) {
    substep(kSubstep, channel_duty);
    carry_s_ -= kSubstep;
  }
}

}  // namespace teleop::emulators
