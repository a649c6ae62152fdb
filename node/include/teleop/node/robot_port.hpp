// What a node's loop drives: a robot that measures (q, qdot), its tip (X, Xdot) and the
// external force, and takes a torque command. The leader's InputDevice (a simulated arm
// moved by the operator model; a real haptic device later) and the follower's plant (the
// simulated soft arm; the pneumatic bridge later) both implement it. Real-time methods
// never allocate or throw.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "teleop/control/sides.hpp"
#include "teleop/input/device_operator.hpp"
#include "teleop/model/model.hpp"
#include "teleop/sim/scenario.hpp"

namespace teleop::node {

class RobotPort {
 public:
  virtual ~RobotPort() = default;
  [[nodiscard]] virtual int dof() const noexcept = 0;
  [[nodiscard]] virtual int task_dim() const noexcept = 0;
  // Refreshes the measurements for session time t_s.
  virtual void measure(double t_s) noexcept = 0;
  [[nodiscard]] virtual const model::VecQ& q() const noexcept = 0;
  [[nodiscard]] virtual const model::VecQ& qdot() const noexcept = 0;
  // sqrt(E|n|^2) of qdot's measurement noise n (rad/s), for the monitors' measurement allowance
  // (monitor/storage_terms.hpp); 0: measured exactly (a simulated arm).
  [[nodiscard]] virtual double qdot_noise_std() const noexcept { return 0.0; }
  [[nodiscard]] virtual const model::VecX& X() const noexcept = 0;
  [[nodiscard]] virtual const model::VecX& Xdot() const noexcept = 0;
  // Leader: the operator's force F_h; follower: the force on the environment F_e.
  [[nodiscard]] virtual const model::VecX& force() const noexcept = 0;
  // The tip as it really is, for the record: a simulated side's truth, which a sensor fault
  // hides from X() (what the law and the peer get). Hardware knows only its measurement.
  [[nodiscard]] virtual const model::VecX& true_X() const noexcept { return X(); }
  [[nodiscard]] virtual const model::VecX& true_Xdot() const noexcept { return Xdot(); }
  [[nodiscard]] virtual double penetration_m() const noexcept { return 0.0; }
  virtual void command(const model::VecQ& tau) noexcept = 0;
  // Lets time pass by dt from t_s with the last command (a simulation integrates; hardware
  // runs by itself). Not called before the session starts: a simulated robot stays at q0.
  virtual void advance(double t_s, double dt) noexcept = 0;
  // Within the scenario's divergence limit and finite.
  [[nodiscard]] virtual bool healthy(double limit) const noexcept = 0;
};

// The leader's haptic input device: the arm the operator moves. Same contract.
using InputDevice = RobotPort;

// One side as a node runs it: the law's model, the law, and the robot it drives.
struct SideSetup {
  // Geometry for the law (Theta enters via Theta_hat); shared with the simulated arm, whose
  // sensor fault evaluates it too.
  std::shared_ptr<model::Model> controller_model;
  std::unique_ptr<control::Side> side;
  std::unique_ptr<RobotPort> robot;
};

// Simulated arm + operator model (sim::Operator) from the scenario's leader section.
// Throws sim::ScenarioError naming the file and field.
[[nodiscard]] SideSetup make_simulated_leader(const sim::Scenario& sc);
// The same simulated arm moved by a person's device instead of the schedule: `op` (built by
// make_device_operator) is ticked once per control tick, before the plant steps.
[[nodiscard]] SideSetup make_device_leader(const sim::Scenario& sc, std::unique_ptr<input::DeviceOperator> op);
// The tip where the simulated leader starts (q0), where a device's target starts.
[[nodiscard]] model::VecX simulated_leader_start(const sim::Scenario& sc);
// Simulated soft follower + walls + disturbance (4.18) from the scenario's follower section.
[[nodiscard]] SideSetup make_simulated_follower(const sim::Scenario& sc);

}  // namespace teleop::node
