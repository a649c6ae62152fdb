// Every gain and bound of the RTSBT (Ch. 4.3) and ATSBT (Ch. 2.4) laws as a named field.
// Filled once at start-up (from a scenario or node config) and validated by validate();
// the real-time step only reads them.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "teleop/model/pseudo_inverse.hpp"
#include "teleop/model/types.hpp"

namespace teleop::control {

// Which estimate of Theta the torque uses.
enum class LawKind {
  kRobust,    // RTSBT: Theta_hat = Theta^0 + u (4.5), u from (4.10)
  kAdaptive,  // ATSBT: dTheta_hat/dt = -Gamma Y^T s (2.15), explicit Euler with dt
};

// How the continuous law is evaluated over a held control period (docs/control.md, "Discrete time").
enum class Discretization {
  kExplicit,  // every term at the sampled state, as written: the dissertation's law, sampled
  kImplicit,  // velocity feedback and robust terms at the predicted end of the period (implicit_step.hpp)
};

// (4.9)-(4.10): ||Theta^0 - Theta|| <= gamma, boundary layer epsilon on ||Y^T s||.
struct RobustParams {
  double gamma = 0.0;     // uncertainty bound gamma_i; 0 turns u off (pure nominal)
  double epsilon = 0.01;  // boundary layer epsilon_i > 0 (>= 0 with the implicit law: 0 = set-valued)
};

// (4.19)-(4.20): end-effector disturbance w with ||w^0 - w|| <= eta.
struct DisturbanceRejectionParams {
  bool enabled = false;
  double eta = 0.0;          // bound eta_i on the disturbance uncertainty
  double varepsilon = 0.01;  // boundary layer varepsilon_i on ||J s|| (> 0; >= 0 when implicit)
  model::VecX w0;            // nominal disturbance w_i^0 (task space; empty = zero)
};

// (2.15): per-parameter adaptation gain (diagonal of Gamma_i).
struct AdaptiveParams {
  model::VecP gamma_diag;  // Gamma_i diagonal, one entry per Theta entry (> 0)
};

// Real actuators saturate; both limits are optional (infinity = off).
struct TorqueLimits {
  double tau_max = std::numeric_limits<double>::infinity();         // |tau_j| <= tau_max
  double rate_max_per_s = std::numeric_limits<double>::infinity();  // |dtau_j/dt| <= rate
};

struct LawParams {
  LawKind kind = LawKind::kRobust;
  Discretization discretization = Discretization::kImplicit;
  // Parameters of the model the implicit step predicts the period with (empty = theta0). The
  // step is stable while this model's inertia and damping stay below twice the plant's.
  model::VecP prediction_theta;
  // Implicit: per-period gain of the residual-force observer that corrects the prediction
  // (implicit_step.hpp); 0 = off. A low-pass of the prediction misses (0.02: ~50 ms at 1 kHz);
  // 0.05-0.1 lagged the misses of planar_robust_tracking's violent re-targeting into instability.
  double observer_gain = 0.02;
  double lambda = 1.0;  // lambda in (4.3): task-space error gain; proofs need lambda*T_bar < 1
  double k_r = 1.0;     // k_r in (4.7) (= the proof's k_p): damping on J s
  double k_J = 0.1;     // k_J in (4.7): gain on the delayed velocity error edot
  model::VecQ K;        // K_i in (4.6): diagonal sliding gain per joint (> 0)
  // Sampled-data cap on K (0 = off): K_jj <= cap M^0_jj(q) / dt, M^0 the model's inertia at
  // Theta^0. -K s is a velocity feedback, unstable under ZOH once K_jj dt / M_jj > ~2; the phi
  // inertia of a (theta, phi) PCC segment scales with theta^2, so near theta = 0 it is.
  double K_sampled_cap = 0.0;
  model::VecP theta0;  // Theta_i^0 (robust) or Theta_hat_i(0) (adaptive)
  RobustParams robust;
  DisturbanceRejectionParams disturbance;
  AdaptiveParams adaptive;
  TorqueLimits limits;
  model::PinvOptions pinv;  // damping of J^+ near rank loss (see pseudo_inverse.hpp)
  // Tracking a reference instead of a remote robot (Ch. 3.3): v also contains J^+ Xdot_ref
  // and a the matching derivative terms. Off for teleoperation, where (4.3) has no feed-forward.
  bool velocity_feedforward = false;
};

// Null-space sub-tasks (App. A.4); psi_s = -gain * grad f, summed over the enabled ones.
struct PostureTask {
  bool enabled = false;
  double gain = 0.0;    // psi = -gain W (q - q_rest)
  model::VecQ q_rest;   // rest configuration
  model::VecQ weights;  // diagonal W (empty = all ones)
};

struct BodyPoint {
  int body = 0;       // body index for Model::body_point
  double s = 1.0;     // arc fraction in [0, 1]
  std::string label;  // for logs ("tip", "seg2_mid", ...)
};

// (A.3)-(A.4) against point obstacles.
struct CollisionAvoidanceTask {
  bool enabled = false;
  double gain = 1.0;  // scales -grad f (the text gives none)
  double r = 0.2;     // smallest safe distance
  double R = 0.6;     // avoidance distance (no effect beyond it)
  // (A.4) is singular at d = r and zero inside r; inside (1 + margin) r we evaluate the
  // gradient at d = (1 + margin) r along the same direction, so a point that got in is pushed out.
  double inside_margin = 0.05;
  std::vector<model::VecX> obstacles;
  std::vector<BodyPoint> points;
};

struct CurvatureLimit {
  int index = 0;      // entry of q
  double min = -1.0;  // q_j^min
  double max = 1.0;   // q_j^max
};

// (A.4.2) f = prod_j 1/((q_j^max - q_j)(q_j - q_j^min)) over the listed entries.
struct CurvatureLimitTask {
  bool enabled = false;
  double gain = 1.0;
  double margin = 1e-3;  // q is clamped this far inside the limits before evaluating f
  std::vector<CurvatureLimit> limits;
};

struct SubtaskParams {
  PostureTask posture;
  CollisionAvoidanceTask collision;
  CurvatureLimitTask curvature;
  double psi_max_norm = std::numeric_limits<double>::infinity();  // saturation of ||psi||
  [[nodiscard]] bool any() const { return posture.enabled || collision.enabled || curvature.enabled; }
};

// Throws std::invalid_argument naming the field when a value is out of range or the
// sizes do not fit a model with `dof` joints, `task_dim` task axes and `num_params` parameters.
void validate(const LawParams& p, int dof, int task_dim, int num_params);
void validate(const SubtaskParams& p, int dof, int task_dim, int num_bodies);

}  // namespace teleop::control
