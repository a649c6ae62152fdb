// First-order stand-in soft plant behind the emulated pneumatic unit, per segment: the
// valves (pneumatic_valves.hpp) -> torque (A minus B) -> curvature (first-order response
// toward tau/k through a play-type hysteresis). Not the dissertation's Lagrangian model (the
// HIL rig runs that: pcc_rig.hpp); kept for the bridge's tests, which need a plant whose
// stiffness is a flag and whose curvature is exactly tau/k at rest.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "teleop/emulators/pneumatic_valves.hpp"

namespace teleop::emulators {

struct PneumaticPlantConfig {
  int segments{3};
  double supply_kpa{137.9};                                 // 20 psi
  double dead_time_s{0.02};                                 // valve + tubing transport delay
  double pressure_tau_s{0.08};                              // compartment fill/exhaust time constant
  double valve_shape{2.5};                                  // p/p_s = (1 - e^{-s u}) / (1 - e^{-s}): saturating valve
  double torque_a_nm{PneumaticValvesConfig{}.torque_a_nm};  // steady torque at full supply, A
  double torque_b_nm{PneumaticValvesConfig{}.torque_b_nm};  // compartment B (differs, as on the rig)
  double stiffness{1.0};                                    // k [Nm/rad]
  double curvature_tau_s{0.25};                             // first-order curvature response
  double hysteresis_rad{0.03};                              // half-width of the play operator
};

class PneumaticPlant {
 public:
  explicit PneumaticPlant(PneumaticPlantConfig cfg);

  // Advances by dt with valve duties per channel (0..10000, [2i] A, [2i+1] B), in 1 ms substeps.
  void step(double dt, std::span<const std::uint16_t> channel_duty);

  [[nodiscard]] const std::vector<double>& curvature() const noexcept { return theta_; }
  [[nodiscard]] const std::vector<double>& curvature_rate() const noexcept { return theta_dot_; }
  [[nodiscard]] const std::vector<double>& pressure_kpa() const noexcept {
    return valves_.pressure_kpa();
  }  // 2 per segment
  [[nodiscard]] const PneumaticPlantConfig& config() const noexcept { return cfg_; }

  // Steady torque and curvature for a constant signed duty in [-1, 1] (no hysteresis):
  // the truth a calibration should recover.
  [[nodiscard]] double steady_torque(double signed_duty) const noexcept { return valves_.steady_torque(signed_duty); }
  void reset() noexcept;

 private:
  void substep(double h, std::span<const std::uint16_t> duty);

  PneumaticPlantConfig cfg_;
  PneumaticValves valves_;
  std::vector<double> theta_, theta_dot_, play_;
  double carry_s_{0};
};

}  // namespace teleop::emulators
