#include "teleop/emulators/pneumatic_valves.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace teleop::emulators {

PneumaticValves::PneumaticValves(PneumaticValvesConfig cfg) : cfg_(cfg) {
  if (cfg_.segments < 1 || cfg_.segments > 6) throw std::invalid_argument("valves: segments must be 1..6");
  if (!(cfg_.pressure_tau_s > 0) || cfg_.dead_time_s < 0)
    throw std::invalid_argument("valves: pressure time constant must be > 0 and dead time >= 0");
  if (!(cfg_.torque_a_nm > 0) || !(cfg_.torque_b_nm > 0)) throw std::invalid_argument("valves: torques must be > 0");
  if (cfg_.torque_play_nm < 0) throw std::invalid_argument("valves: torque play must be >= 0");
  reset(1e-3);
}

void PneumaticValves::reset(double h) noexcept {
  const auto n = static_cast<std::size_t>(cfg_.segments);
  delay_steps_ = static_cast<std::size_t>(std::lround(cfg_.dead_time_s / h));
  pressure_.assign(2 * n, 0.0);
  torque_.assign(n, 0.0);
  history_.assign((delay_steps_ + 1) * n, {0, 0});
  history_at_ = 0;
}

double PneumaticValves::steady_torque(double signed_duty) const noexcept {
  const double u = std::clamp(std::abs(signed_duty), 0.0, 1.0);
  const double s = cfg_.valve_shape;
  const double frac = (1.0 - std::exp(-s * u)) / (1.0 - std::exp(-s));
  return signed_duty >= 0 ? cfg_.torque_a_nm * frac : -cfg_.torque_b_nm * frac;
}

void PneumaticValves::substep(double h, std::span<const std::uint16_t> duty) noexcept {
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
  const double lag = 1.0 - std::exp(-h / cfg_.pressure_tau_s);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& d = history_[read_at * n + i];
    double torque = 0;
    for (std::size_t c = 0; c < 2; ++c) {
      const double u = std::clamp(d[c] / 10000.0, 0.0, 1.0);
      const double target = cfg_.supply_kpa * (1.0 - std::exp(-s * u)) / norm;
      double& p = pressure_[2 * i + c];
      p += (target - p) * lag;
      torque += (c == 0 ? cfg_.torque_a_nm : -cfg_.torque_b_nm) * p / cfg_.supply_kpa;
    }
    // Play: the applied torque only follows once the pneumatic torque leaves a band of +-play.
    torque_[i] = std::clamp(torque_[i], torque - cfg_.torque_play_nm, torque + cfg_.torque_play_nm);
  }
  history_at_ = (history_at_ + 1) % slots;
}

}  // namespace teleop::emulators
