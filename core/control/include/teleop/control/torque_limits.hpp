// Per-joint torque saturation and rate limit applied after the law: real actuators
// saturate and cannot step their output, and a rate limit also tames the sampled-data
// torque spikes SEED_NOTES 7 reports at start-up.
#pragma once

#include "teleop/control/params.hpp"

namespace teleop::control {

struct LimitStatus {
  bool saturated = false;
  bool rate_limited = false;
};

// Limits tau in place. prev is the torque applied on the previous tick (updated to the
// new value); has_prev false on the first tick skips the rate limit.
LimitStatus apply_torque_limits(const TorqueLimits& lim, double dt, bool has_prev, model::VecQ& prev,
                                model::VecQ& tau) noexcept;

}  // namespace teleop::control
