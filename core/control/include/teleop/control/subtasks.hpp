// Null-space sub-tasks of the redundant follower (App. A.4): psi_s = -grad f of posture,
// collision-avoidance (A.3-A.4) and curvature-limit (A.4.2) costs, summed, plus d psi/dt
// so that a_s = dv_s/dt can contain d/dt[(I - J^+ J) psi] without numerical differentiation
// in time. Posture and curvature limits use their analytic Hessians; collision avoidance
// uses Model::body_point_rate (exact in the core/model robots, a configuration-space
// difference along qdot in the interface's default).
#pragma once

#include <limits>

#include "teleop/control/params.hpp"
#include "teleop/model/model.hpp"

namespace teleop::control {

struct SubtaskStatus {
  double min_obstacle_distance = std::numeric_limits<double>::infinity();  // over points x obstacles
  bool psi_saturated = false;
};

class NullSpaceSubtasks {
 public:
  NullSpaceSubtasks() = default;
  // Validates p against the model (throws std::invalid_argument at start-up).
  NullSpaceSubtasks(const model::Model& m, SubtaskParams p);

  [[nodiscard]] bool active() const noexcept { return params_.any(); }
  [[nodiscard]] const SubtaskParams& params() const noexcept { return params_; }

  // psi(q) and d psi/dt along qdot. No allocation.
  SubtaskStatus evaluate(const model::Model& m, const model::VecQ& q, const model::VecQ& qdot, model::VecQ& psi,
                         model::VecQ& psi_dot) const noexcept;

  // Collision-avoidance part only, and the smallest point-obstacle distance (also used by
  // the simulator to report clearance).
  double collision_psi(const model::Model& m, const model::VecQ& q, model::VecQ& psi) const noexcept;

 private:
  // psi (and d psi/dt when psi_dot and qdot are given) of collision avoidance.
  double collision_terms(const model::Model& m, const model::VecQ& q, const model::VecQ* qdot, model::VecQ& psi,
                         model::VecQ* psi_dot) const noexcept;
  SubtaskParams params_;
};

}  // namespace teleop::control
