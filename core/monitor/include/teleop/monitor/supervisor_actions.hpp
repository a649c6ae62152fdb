// What the Supervisor's outputs do to a side's torque command, shared by the simulator
// (sim/src/monitor_wiring.cpp) and the nodes (node/src/supervision.cpp) so both apply the
// same actions: the follower blends to a static hold torque as the ramp falls, the leader's
// coupling ramps and gets extra task-space damping. No allocation (the Data is the caller's).
#pragma once

#include "teleop/model/model.hpp"
#include "teleop/model/types.hpp"

namespace teleop::monitor {

// Follower hold: tau = ramp tau + (1 - ramp) tau_hold, tau_hold = Y(q, qdot, 0, 0) Theta^0 = K q + G(q)
// with the nominal parameters (holds the current configuration statically). Nothing when ramp >= 1.
void apply_follower_hold(const model::Model& ctrl, model::Data& d, const model::VecP& theta0, double ramp,
                         const model::VecQ& q, const model::VecQ& qdot, model::VecQ& tau) noexcept;

// Leader: tau = ramp tau - J_r^T (damping Xdot_r). Nothing when ramp >= 1 and damping == 0.
void apply_leader_coupling(const model::Model& ctrl, model::Data& d, double ramp, double damping_n_s_m,
                           const model::VecQ& q, const model::VecQ& qdot, const model::VecX& Xdot,
                           model::VecQ& tau) noexcept;

// The unmodelled power (storage_terms.hpp) of the torque actually applied after the actions:
// max(0, s^T (tau - tau_raw)) + 1/2 |s^T (tau - tau_prev)| (the second term only with a previous tick).
[[nodiscard]] double applied_unmodelled_power(const model::VecQ& s, const model::VecQ& tau, const model::VecQ& tau_raw,
                                              const model::VecQ* tau_prev) noexcept;

}  // namespace teleop::monitor
