// The emulated pneumatic unit's actuation, per segment: valve duty -> dead time (valve and
// tubing) -> compartment pressure (saturating valve curve, first-order fill/exhaust lag) ->
// torque A minus B (2.6.1: two compartments per segment, one active) -> optional play on the
// torque (stiction of the sleeve). Shared by the PCC rig and the first-order stand-in.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace teleop::emulators {

struct PneumaticValvesConfig {
  int segments{3};
  double supply_kpa{137.9};     // 20 psi (2.6.1)
  double dead_time_s{0.02};     // valve + tubing transport delay
  double pressure_tau_s{0.08};  // compartment fill/exhaust time constant
  double valve_shape{2.5};      // p/p_s = (1 - e^{-s u}) / (1 - e^{-s}): saturating valve
  // Steady torque at full supply. Chosen to cover what planar_rtsbt_rig.yaml asks in steady
  // tracking (|tau| <= its limits.tau_max = 2 Nm); the two compartments differ, as on the rig.
  double torque_a_nm{2.4};
  double torque_b_nm{2.2};
  double torque_play_nm{0.0};  // half-width of a play operator on the torque (0 = none)
};

class PneumaticValves {
 public:
  explicit PneumaticValves(PneumaticValvesConfig cfg);  // throws std::invalid_argument

  // One substep of h with duties per channel (0..10000, [2i] A, [2i+1] B). No allocation.
  // The caller steps at a fixed h; the dead time is counted in substeps of that h.
  void substep(double h, std::span<const std::uint16_t> channel_duty) noexcept;

  [[nodiscard]] const std::vector<double>& torque_nm() const noexcept { return torque_; }       // per segment
  [[nodiscard]] const std::vector<double>& pressure_kpa() const noexcept { return pressure_; }  // 2 per segment
  [[nodiscard]] const PneumaticValvesConfig& config() const noexcept { return cfg_; }
  // Steady torque for a constant signed duty in [-1, 1] (no play): what a calibration recovers.
  [[nodiscard]] double steady_torque(double signed_duty) const noexcept;
  // Sizes the dead-time ring for substeps of h and clears the state.
  void reset(double h) noexcept;

 private:
  PneumaticValvesConfig cfg_;
  std::vector<double> pressure_, torque_;
  std::vector<std::array<std::uint16_t, 2>> history_;  // per substep, ring buffer for the dead time
  std::size_t history_at_{0};
  std::size_t delay_steps_{0};
};

}  // namespace teleop::emulators
