// One side of the task-space bilateral teleoperator: RTSBT (Ch. 4.3, corrected per
// SEED_NOTES 3) or ATSBT (Ch. 2.4). The same class drives the rigid leader (square J,
// no sub-tasks) and the redundant soft follower (null-space sub-tasks), and a reference
// tracker (Ch. 3.3) when the "remote" is a desired trajectory.
//
// Built once from the controller's model (its geometry; parameters enter only through
// Theta_hat) with a Data workspace; step() is noexcept and allocation-free.
#pragma once

#include <memory>

// pseudo_inverse.hpp uses determinant()/inverse() but includes only Eigen/Core.
#include <Eigen/LU>

#include "teleop/control/implicit_step.hpp"
#include "teleop/control/params.hpp"
#include "teleop/control/robust_terms.hpp"
#include "teleop/control/subtasks.hpp"
#include "teleop/control/torque_limits.hpp"
#include "teleop/model/model.hpp"

namespace teleop::control {

// The remote side's delayed task-space state, X_j(t - T_j) and Xdot_j(t - T_j).
// Xddot is used only with velocity_feedforward (reference tracking); otherwise zero/empty.
struct RemoteState {
  model::VecX X;
  model::VecX Xdot;
  model::VecX Xddot;
};

// Everything one tick computed, for the torque and for logs/monitors.
struct LawOutput {
  model::VecQ tau;          // torque after limits
  model::VecQ tau_raw;      // the continuous law (4.6)/(4.19) at the sampled state (what the proof reasons about)
  model::VecQ tau_law;      // the discretized law before limits (= tau_raw when explicit)
  model::VecQ s_next;       // implicit: predicted s at the end of the period (= s when explicit)
  int implicit_sweeps = 0;  // implicit: Gauss-Seidel sweeps between u and delta
  model::VecQ f_hat;        // implicit: the observer's residual force in the prediction
  bool implicit_fallback = false;  // implicit: the prediction model was not positive definite; explicit law held
  model::VecX X, Xdot;             // own tip position and velocity
  model::VecX e, edot;             // e_i = X_remote(t - T) - X_i, edot_i = Xdot_remote(t - T) - Xdot_i
  model::VecQ s, v, a;             // sliding signal (4.3 corrected), v = qdot - s, a = dv/dt
  model::VecQ K_applied;           // K of (4.6) this tick (= K unless K_sampled_cap lowered entries)
  model::VecX Js;                  // r_i = J_i s_i (Def. 4.1)
  model::VecX taubar;              // coordinating force (4.7)
  model::VecP theta_hat;           // parameter estimate used this tick
  model::VecP u;                   // robust parameter term (4.10); zero for ATSBT
  model::VecX delta;               // disturbance term (4.20); zero when off
  model::VecQ psi;                 // null-space sub-task velocity
  LayerResult robust_layer;
  LayerResult disturbance_layer;
  SubtaskStatus subtask;
  LimitStatus limits;
  model::PinvResult pinv;
  // Power outside the proof's continuous-time closed loop (docs/monitor.md): the ZOH hold term
  // 1/2 |s_k^T (tau_k - tau_{k-1})| plus max(0, s_k^T (tau_k - tau_raw,k)), W; the second covers
  // the limiter and the implicit discretization (both make tau differ from the continuous law).
  double unmodelled_power = 0.0;
};

class TaskSpaceLaw {
 public:
  // model: the controller's model (kept by reference: it must outlive the law).
  // Throws std::invalid_argument on inconsistent parameters (start-up only).
  TaskSpaceLaw(const model::Model& model, LawParams params, SubtaskParams subtasks = {});

  // One control tick. dt is the control period (integrates ATSBT and rate limits).
  const LawOutput& step(const model::VecQ& q, const model::VecQ& qdot, const RemoteState& remote, double dt) noexcept;

  // Restart the adaptive estimate, the rate limiter and the implicit step's observer (e.g. on
  // re-activation).
  void reset() noexcept;

  // The torque actually applied over the last period when a caller changed step()'s output
  // (a supervisor's ramp or damping): the implicit step's observer must see what the plant got.
  void note_applied_torque(const model::VecQ& tau) noexcept {
    if (prediction_) implicit_.applied(tau, dt_last_);
  }

  // New lambda (4.3) from a lambda scheduler, with its rate: a = d/dt(J^+ lambda e) gains
  // J^+ lambda_dot e, so the command has no step while lambda moves.
  void set_lambda(double lambda, double lambda_dot) noexcept {
    params_.lambda = lambda;
    lambda_dot_ = lambda_dot;
  }

  [[nodiscard]] const LawParams& params() const noexcept { return params_; }
  [[nodiscard]] const LawOutput& output() const noexcept { return out_; }
  [[nodiscard]] const model::Model& model() const noexcept { return model_; }
  [[nodiscard]] const NullSpaceSubtasks& subtasks() const noexcept { return subtasks_; }

 private:
  // The parts of step(), in its order (each reads what the ones before wrote into out_).
  void reference(const model::VecQ& q, const model::VecQ& qdot, const RemoteState& remote) noexcept;  // (4.3)
  void parameter_estimate(const model::VecQ& q, const model::VecQ& qdot, double dt) noexcept;         // (4.5), (2.15)
  void continuous_torque(const model::VecQ& q, const model::VecQ& qdot, double dt) noexcept;  // (4.6), (4.7), (4.19)
  void implicit_torque(const model::VecQ& q, const model::VecQ& qdot, double dt) noexcept;    // over the period
  void limit(double dt) noexcept;                                                             // the actuator's limits

  const model::Model& model_;
  LawParams params_;
  NullSpaceSubtasks subtasks_;
  model::Data data_;
  std::unique_ptr<model::Model> nominal_;  // Theta^0 copy for K_sampled_cap (else null)
  model::Data nominal_data_;
  std::unique_ptr<model::Model> prediction_;  // implicit: the model the period is predicted with
  model::Data prediction_data_;
  ImplicitStep implicit_;
  ImplicitStepOutput implicit_out_;
  model::VecP theta_adaptive_;
  model::VecQ tau_prev_;
  double lambda_dot_ = 0.0;
  double dt_last_ = 1e-3;
  bool has_prev_ = false;
  LawOutput out_;
  model::VecX r_;  // r of the tick (4.3), which taubar (4.7) uses again
};

}  // namespace teleop::control
