// The simulated robot: a truth Model integrated at the plant rate with the torque held
// (zero-order hold) between control ticks. Task-space forces at the tip (operator,
// wall, disturbance) are evaluated inside every integrator stage, so stiff contact
// and operator dampers are resolved at the plant rate, not the control rate.
#pragma once

#include <memory>

#include "teleop/model/model.hpp"

namespace teleop::sim {

enum class Integrator {
  kRk4,           // classical 4-stage Runge-Kutta
  kSemiImplicit,  // symplectic Euler: qdot first, then q with the new qdot (1 stage)
  // Linearly implicit Euler: (M + h (C + B)) qdot+ = M qdot + h (tau + J^T F - K q - G),
  // q+ = q + h qdot+. One stage, and stable for any damping: the small-inertia modes of
  // the 4.6 follower (B/M ~ 2e4 1/s) would need RK4 above 10 kHz.
  kImplicitDamping,
};

// A force at the tip as a function of time and tip state (world frame, N).
class TipForce {
 public:
  virtual ~TipForce() = default;
  [[nodiscard]] virtual model::VecX force(double t, const model::VecX& X, const model::VecX& Xdot) const = 0;
};

class Plant {
 public:
  // Takes ownership of the truth model. Allocates here only.
  Plant(std::unique_ptr<model::Model> truth, model::VecQ q0, model::VecQ qdot0, Integrator integ);

  // Advances by h with the torque tau held. tip_force may be null. No allocation.
  void step(double t, double h, const model::VecQ& tau, const TipForce* tip_force) noexcept;

  [[nodiscard]] const model::VecQ& q() const noexcept { return q_; }
  [[nodiscard]] const model::VecQ& qdot() const noexcept { return qdot_; }
  [[nodiscard]] const model::Model& model() const noexcept { return *model_; }
  // Tip position/velocity at the current state (recomputed by update_kinematics()).
  void update_kinematics() noexcept;
  [[nodiscard]] const model::VecX& X() const noexcept { return X_; }
  [[nodiscard]] const model::VecX& Xdot() const noexcept { return Xdot_; }
  [[nodiscard]] bool finite() const noexcept { return q_.allFinite() && qdot_.allFinite(); }

 private:
  void implicit_damping_step(double t, double h, const model::VecQ& tau, const TipForce* f) noexcept;
  void accel(double t, const model::VecQ& q, const model::VecQ& qd, const model::VecQ& tau, const TipForce* f,
             model::VecQ& qdd) noexcept;

  std::unique_ptr<model::Model> model_;
  model::Data data_;
  model::VecQ q_, qdot_;
  model::VecX X_, Xdot_;
  Integrator integ_;
};

}  // namespace teleop::sim
