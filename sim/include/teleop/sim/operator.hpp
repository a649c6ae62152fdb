// Simulated human operator (4.5, Remark 4.3): a spring-damper pulling the leader's tip
// toward the target of the current phase, saturated per axis, and absent in free phases.
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "teleop/model/types.hpp"
#include "teleop/sim/plant.hpp"

namespace teleop::sim {

struct Phase {
  double start_s = 0.0;
  double end_s = 0.0;
  std::optional<model::VecX> target;  // none = free motion
};

struct OperatorParams {
  double stiffness = 0.0;  // K_P, N/m per axis
  double damping = 0.0;    // K_D, Ns/m per axis
  double force_max = std::numeric_limits<double>::infinity();  // |F_h,i| per axis, N
  std::vector<Phase> schedule;  // forced phases; time not covered is free motion
};

class Operator final : public TipForce {
 public:
  explicit Operator(OperatorParams p) : p_(std::move(p)) {}
  // F_h = sat(K_P (X_des - X) - K_D Xdot) in a forced phase, else 0.
  [[nodiscard]] model::VecX force(double t, const model::VecX& X, const model::VecX& Xdot) const override;
  // The forced phase active at t, if any.
  [[nodiscard]] const Phase* active(double t) const noexcept;
  [[nodiscard]] const OperatorParams& params() const noexcept { return p_; }

 private:
  OperatorParams p_;
};

// The schedule completed with the free gaps, covering [0, duration].
std::vector<Phase> full_schedule(const std::vector<Phase>& forced, double duration_s);

}  // namespace teleop::sim
