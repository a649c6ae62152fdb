// The follower's surroundings: walls as spring-damper half-spaces acting on the tip
// (contact force reported), point obstacles (for clearance checks and the avoidance
// sub-task), and end-effector disturbances w_s(t) as sums of sines ((4.24) or user's).
#pragma once

#include <vector>

#include "teleop/model/types.hpp"
#include "teleop/sim/plant.hpp"

namespace teleop::sim {

// Half-space {x : n.x > offset} is solid; penetration p = n.x - offset > 0 gives the
// reaction -(k p + d n.Xdot) n on the robot (damping only while penetrating and only
// pushing, so the wall never pulls).
struct Wall {
  model::VecX normal;  // unit normal pointing into the wall
  double offset = 0.0;
  double stiffness = 1050.0;  // N/m (Ch. 2.5.3)
  double damping = 10.0;      // Ns/m
};

struct SineTerm {
  int axis = 0;
  double amplitude = 0.0;
  double omega_rad_s = 0.0;
  double phase_rad = 0.0;
};

// w(t) = sum amplitude sin(omega t + phase) on each axis.
struct Disturbance {
  std::vector<SineTerm> terms;
  [[nodiscard]] model::VecX at(double t, int dim) const;
  // (4.24) of the dissertation.
  static Disturbance eq_4_24();
};

struct ContactState {
  double penetration_m = 0.0;  // max over walls, 0 when free
  model::VecX F_e;             // force the robot exerts on the environment (= -reaction)
};

ContactState wall_contact(const std::vector<Wall>& walls, const model::VecX& X, const model::VecX& Xdot);

// Everything acting on the follower's tip: -F_e + w (4.18).
class FollowerTipForce final : public TipForce {
 public:
  FollowerTipForce(std::vector<Wall> walls, Disturbance w) : walls_(std::move(walls)), w_(std::move(w)) {}
  [[nodiscard]] model::VecX force(double t, const model::VecX& X, const model::VecX& Xdot) const override;
  [[nodiscard]] const std::vector<Wall>& walls() const noexcept { return walls_; }
  [[nodiscard]] const Disturbance& disturbance() const noexcept { return w_; }

 private:
  std::vector<Wall> walls_;
  Disturbance w_;
};

}  // namespace teleop::sim
