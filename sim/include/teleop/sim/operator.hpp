// Simulated human operator (4.5, Remark 4.3): a spring-damper pulling the leader's tip
// toward the target of the current phase, saturated per axis, and absent in free phases.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "teleop/model/types.hpp"
#include "teleop/sim/plant.hpp"

namespace teleop::sim {

struct Phase {
  double start_s = 0.0;
  double end_s = 0.0;
  std::optional<model::VecX> target;  // none = free motion
};

// How a person's device (teleop_leader --input) commands the leader instead of the schedule:
// the scenario's `operator.input` block as written; input/ resolves the names (docs/input.md).
struct DeviceMapSpec {
  std::vector<std::string> axes;  // task axis i <- this device axis, '-' in front flips it
  std::string engage_button;      // held = engaged (dead-man)
  double full_scale = 0.0;        // raw reading at full deflection (0: the device's own range)
};

struct InputSpec {
  std::string command = "target";     // target: device = target velocity; force: device = force on the tip
  double scale = 0.2;                 // m/s (target) or N (force) at full deflection
  double dead_band = 0.1;             // fraction of full deflection read as zero
  double rate_max = 0.25;             // |target velocity| m/s, or |dF/dt| N/s
  std::vector<double> workspace_min;  // box for the target (empty: the start tip -+ workspace_half_m)
  std::vector<double> workspace_max;
  double workspace_half_m = 0.5;
  double silence_timeout_s = 0.1;  // no sample from the device thread this long -> lost
  double hold_damping = 40.0;      // Ns/m added while disengaged or lost
  double blend_s = 0.2;            // hold damping and force fade in/out over this
  DeviceMapSpec spacemouse{{"x", "-z", "y"}, "0", 350.0};
  DeviceMapSpec gamepad{{"ABS_X", "-ABS_Y", "-ABS_RY"}, "BTN_TL", 0.0};
};

struct OperatorParams {
  double stiffness = 0.0;                                      // K_P, N/m per axis
  double damping = 0.0;                                        // K_D, Ns/m per axis
  double force_max = std::numeric_limits<double>::infinity();  // |F_h,i| per axis, N
  std::vector<Phase> schedule;                                 // forced phases; time not covered is free motion
  InputSpec input;                                             // used only when a device drives the leader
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
