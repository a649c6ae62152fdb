// Supervisor actions on the torque command (see supervisor_actions.hpp).
#include "teleop/monitor/supervisor_actions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace teleop::monitor {

void apply_leader_coupling(const model::Model& ctrl, model::Data& d, double ramp, double damping_n_s_m,
                           const model::VecQ& q, const model::VecQ& qdot, const model::VecX& Xdot,
                           model::VecQ& tau) noexcept {
  if (ramp >= 1.0 && damping_n_s_m <= 0.0) return;
  tau = ramp * tau;
  if (damping_n_s_m > 0.0) {
    ctrl.compute_kinematics(d, q, qdot);
    tau.noalias() -= d.J.transpose() * (damping_n_s_m * Xdot);
  }
}

double applied_unmodelled_power(const model::VecQ& s, const model::VecQ& tau, const model::VecQ& tau_raw,
                                const model::VecQ* tau_prev) noexcept {
  double u = std::max(0.0, s.dot(tau - tau_raw));
  if (tau_prev != nullptr) u += 0.5 * std::abs(s.dot(tau - *tau_prev));
  return u;
}

void set_peer_inputs(SupervisorInputs& in, Mode peer_mode, bool have_peer_X, const model::VecX& X,
                     const model::VecX& peer_X) noexcept {
  in.peer_holds = peer_mode == Mode::kHold || peer_mode == Mode::kFault;
  in.peer_gap_m =
      have_peer_X && peer_X.size() == X.size() ? (X - peer_X).norm() : std::numeric_limits<double>::infinity();
}

}  // namespace teleop::monitor
