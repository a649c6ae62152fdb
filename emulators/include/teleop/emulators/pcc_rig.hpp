// The emulated rig's soft arm: the pneumatic valves (pneumatic_valves.hpp) driving the same
// PCC Lagrangian truth plant that teleop_sim and `teleop_follower --plant sim` integrate (built by
// sim::build_arm: the scenario's follower plant_model or model, true Theta, q0, integrator, at the
// plant rate), so a HIL session and a simulated one differ only in the actuation and measurement
// path, not in the robot.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "teleop/emulators/pneumatic_valves.hpp"
#include "teleop/sim/plant.hpp"
#include "teleop/sim/scenario.hpp"

namespace teleop::emulators {

class PccRig {
 public:
  static constexpr double kSubstep = 1e-3;  // valves and the emulator loop: 1 kHz

  // Builds the follower's truth plant from the scenario (start-up, allocates). Throws
  // ScenarioError naming the file when the follower is not a planar PCC arm with one
  // segment per degree of freedom of equal length (what the marker layout assumes).
  // valves.segments is set from the model.
  PccRig(const sim::Scenario& sc, PneumaticValvesConfig valves);

  // Advances by one substep (1 ms) with the board's channel duties. No allocation.
  void step(std::span<const std::uint16_t> channel_duty) noexcept;
  void reset();  // back to the scenario's q0, qdot0, valves vented (allocates: not in the loop)

  [[nodiscard]] std::span<const double> curvature() const noexcept { return {plant_->q().data(), dof()}; }
  [[nodiscard]] std::span<const double> curvature_rate() const noexcept { return {plant_->qdot().data(), dof()}; }
  [[nodiscard]] const std::vector<double>& pressure_kpa() const noexcept { return valves_.pressure_kpa(); }
  [[nodiscard]] const std::vector<double>& torque_nm() const noexcept { return valves_.torque_nm(); }
  [[nodiscard]] const PneumaticValves& valves() const noexcept { return valves_; }
  [[nodiscard]] const sim::Plant& plant() const noexcept { return *plant_; }
  [[nodiscard]] std::size_t dof() const noexcept { return static_cast<std::size_t>(plant_->model().dof()); }
  [[nodiscard]] double segment_length_m() const noexcept { return segment_length_m_; }
  [[nodiscard]] double time_s() const noexcept { return t_; }

 private:
  // Order matters: the constructor fills q0_, qdot0_ and the length while building plant_.
  const sim::Scenario sc_;
  model::VecQ q0_, qdot0_;
  double segment_length_m_{0};
  std::unique_ptr<sim::Plant> plant_;
  PneumaticValves valves_;
  model::VecQ tau_;
  int sub_{1};
  double t_{0};
};

}  // namespace teleop::emulators
