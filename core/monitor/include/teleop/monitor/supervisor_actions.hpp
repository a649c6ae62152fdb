// What the Supervisor's outputs do to the leader's torque command, shared by the simulator
// (sim/src/monitor_wiring.cpp) and the nodes (node/src/supervision.cpp): the coupling ramps
// and extra task-space damping is added; and the unmodelled power of the torque actually
// applied. (Both hold the follower by its reference, not by a torque.) No allocation.
#pragma once

#include "teleop/model/model.hpp"
#include "teleop/model/types.hpp"
#include "teleop/monitor/supervisor.hpp"

namespace teleop::monitor {

// Leader: tau = ramp tau - J_r^T (damping Xdot_r). Nothing when ramp >= 1 and damping == 0.
void apply_leader_coupling(const model::Model& ctrl, model::Data& d, double ramp, double damping_n_s_m,
                           const model::VecQ& q, const model::VecQ& qdot, const model::VecX& Xdot,
                           model::VecQ& tau) noexcept;

// The unmodelled power (storage_terms.hpp) of the torque actually applied after the actions:
// max(0, s^T (tau - tau_raw)) + 1/2 |s^T (tau - tau_prev)| (the second term only with a previous tick).
[[nodiscard]] double applied_unmodelled_power(const model::VecQ& s, const model::VecQ& tau, const model::VecQ& tau_raw,
                                              const model::VecQ* tau_prev) noexcept;

// What a follower's supervisor knows of its leader (supervisor.hpp: peer_holds, peer_gap_m):
// the leader's last reported mode, and the distance from the follower's tip X to the leader's
// newest one (infinite before the first: a follower does not couple to a leader it has not seen).
void set_peer_inputs(SupervisorInputs& in, Mode peer_mode, bool have_peer_X, const model::VecX& X,
                     const model::VecX& peer_X) noexcept;

}  // namespace teleop::monitor
