// Stand-in soft plant behind the emulated pneumatic unit, per segment: valve duty ->
// compartment pressure (dead time, first-order lag, saturating valve curve) -> torque
// (A minus B) -> curvature (first-order response toward tau/k through a play-type
// hysteresis). Not the dissertation's Lagrangian model: just the actuator behaviour the
// bridge must cope with (slow response, dead time, hysteresis, 2.6.1.3 / SEED_NOTES 6).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace teleop::sim::emulators {

struct PneumaticPlantConfig {
  int segments{3};
  double supply_kpa{137.9};        // 20 psi
  double dead_time_s{0.02};        // valve + tubing transport delay
  double pressure_tau_s{0.08};     // compartment fill/exhaust time constant
  double valve_shape{2.5};         // p/p_s = (1 - e^{-s u}) / (1 - e^{-s}): saturating valve
  double torque_a_nm{0.9};         // steady torque at full supply, compartment A
  double torque_b_nm{0.8};         // compartment B (the two differ, as on the rig)
  double stiffness{1.0};           // k [Nm/rad]
  double curvature_tau_s{0.25};    // first-order curvature response
  double hysteresis_rad{0.03};     // half-width of the play operator
};

class PneumaticPlant {
 public:
  explicit PneumaticPlant(PneumaticPlantConfig cfg);

  // Advances by dt with valve duties per channel (0..10000, [2i] A, [2i+1] B), in 1 ms substeps.
  void step(double dt, std::span<const std::uint16_t> channel_duty);

  [[nodiscard]] const std::vector<double>& curvature() const noexcept { return theta_; }
  [[nodiscard]] const std::vector<double>& curvature_rate() const noexcept { return theta_dot_; }
  [[nodiscard]] const std::vector<double>& pressure_kpa() const noexcept { return pressure_; }  // 2 per segment
  [[nodiscard]] const PneumaticPlantConfig& config() const noexcept { return cfg_; }

  // Steady torque and curvature for a constant signed duty in [-1, 1] (no hysteresis):
  // the truth a calibration should recover.
  [[nodiscard]] double steady_torque(double signed_duty) const noexcept;
  void reset() noexcept;

 private:
  void substep(double h, std::span<const std::uint16_t> duty);

  PneumaticPlantConfig cfg_;
  std::vector<double> theta_, theta_dot_, play_, pressure_;
  std::vector<std::array<std::uint16_t, 2>> history_;  // per ms, ring buffer for the dead time
  std::size_t history_at_{0};
  std::size_t delay_steps_{0};
  double carry_s_{0};
};

}  // namespace teleop::sim::emulators
