// Optional actuator between the controller's torque command and the plant: dead time
// (whole control ticks), first-order lag and a torque rate limit. SEED_NOTES 7: the 4.6
// follower is only stable under 1 kHz sampled control when such slow actuation is in
// the loop, as it is on the pneumatic rig.
#pragma once

#include <cmath>
#include <vector>

#include "teleop/model/types.hpp"

namespace teleop::sim {

struct ActuatorParams {
  bool enabled = false;
  double time_constant_s = 0.0;  // first-order lag T_a (0 = none)
  double dead_time_s = 0.0;      // transport delay of the command, rounded to control ticks
  double rate_limit_per_s = std::numeric_limits<double>::infinity();  // |dtau/dt| of the output
};

class Actuator {
 public:
  Actuator(const ActuatorParams& p, int dof, double control_dt);

  // Called once per control tick with the new command.
  void command(const model::VecQ& tau_cmd) noexcept;
  // Advances the lag and rate limit by one plant step h; returns the applied torque.
  const model::VecQ& advance(double h) noexcept;
  [[nodiscard]] const model::VecQ& output() const noexcept { return out_; }

 private:
  ActuatorParams p_;
  std::vector<model::VecQ> fifo_;  // dead-time ring, sized at start-up
  std::size_t head_ = 0;
  model::VecQ delayed_, out_;
};

}  // namespace teleop::sim
