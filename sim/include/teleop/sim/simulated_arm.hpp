// One simulated side's robot, as teleop_sim and the nodes (--plant sim) both run it: the truth
// plant (the side's plant_model, or its model with the true parameters), the geometry-only
// controller model the law uses, the actuator between command and plant, the FEM mapping when
// the truth is an FEM plant (2.5.1), and the side's sensor fault. One construction and one step
// for both, so the same scenario file gives the same plant in either.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "teleop/model/fem_plant.hpp"
#include "teleop/model/model.hpp"
#include "teleop/sim/actuator.hpp"
#include "teleop/sim/plant.hpp"
#include "teleop/sim/scenario.hpp"
#include "teleop/sim/sensor_fault.hpp"

namespace teleop::sim {

struct SimulatedArm {
  std::shared_ptr<model::Model> controller_model;  // geometry for the law (Theta enters via Theta_hat)
  std::unique_ptr<Plant> plant;
  std::unique_ptr<Actuator> actuator;
  const model::FemPlant* fem = nullptr;  // truth is the FEM plant: map q and tau (2.5.1)
  model::VecQ q, qdot, tau_plant;        // measured in controller coordinates; torque in plant ones
  std::optional<SensorFault> sensor;     // sensor_fault: the side sees (and sends) a faulty q
  model::Data sensed;                    // the controller model's kinematics at the faulty q

  // The plant's kinematics, then q and qdot as the side measures them at time t.
  void measure(double t = 0.0) noexcept;
  // The tip the side reports: the plant's, or where the faulty sensor puts it.
  void tip(model::VecX& X, model::VecX& Xdot) const noexcept;
  // The commanded torque (controller coordinates) in the plant's coordinates.
  [[nodiscard]] const model::VecQ& plant_torque(const model::VecQ& tau) noexcept;
  // One control period from t: `sub` plant steps of dt / sub, each with the actuator's output
  // for that step and the tip force f (the operator's, or the environment's).
  void advance(double t, double dt, int sub, const TipForce* f) noexcept;
  // The truth left the scenario's divergence bounds (or is not finite).
  [[nodiscard]] bool out_of_bounds(double limit) const noexcept;
};

// Builds the side `s` ("leader" / "follower" for the messages) of scenario `sc` at control
// period dt. Throws ScenarioError naming the file and the field.
[[nodiscard]] SimulatedArm build_arm(const SideSpec& s, const std::string& where, const Scenario& sc, double dt);

}  // namespace teleop::sim
