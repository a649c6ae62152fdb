// The discrete-time-consistent evaluation of RTSBT over one held control period h
// (docs/control.md, "Discrete time"). The continuous law (4.6) is unchanged; what changes is
// where its velocity feedback and its set-valued robust terms are evaluated: at the sliding
// signal s+ the step itself produces, predicted with the nominal model,
//   (M0 + h B0)(qdot+ - qdot) = h (tau - (C0 + B0) qdot - K0 q - G0),   s+ = s - h a + (qdot+ - qdot),
//   tau = tau_base - D (s+ - s) + Y u + J^T delta,
//   u in -gamma Sat_eps(Y^T s+)  (4.10),   delta in -eta Sat_veps(J s+)  (4.20),
// with D = K + (k_r + k_J) J^T J the law's own velocity feedback (-K s and -J^T taubar, 4.6-4.7)
// and tau_base the law with u = delta = 0 at (q, qdot). As h -> 0 it tends to the continuous
// law; for any h the damping part is contractive (backward Euler), the robust terms saturate
// with a width set by h (no chattering) and reach their surfaces in finitely many steps.
// Premise: the prediction's step matrix M0 + h B0 stays below twice the plant's along the
// directions D acts on (checked per scenario in docs/control.md).
// The prediction is corrected by a residual force f_hat that a slow observer estimates from how
// far the measured qdot landed from the predicted one (gain observer_gain per period): without it
// the terms reach the surface of the nominal model, and the plant stays O(h |Y Theta~| / M0) off it.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "teleop/control/ball_inclusion.hpp"
#include "teleop/control/robust_terms.hpp"
#include "teleop/model/model.hpp"

namespace teleop::control {

struct ImplicitStepInput {
  double h = 1e-3;                       // the held period [s]
  const model::Data* nominal = nullptr;  // prediction model's M0, C0 (via C), B0, Kq, G at (q, qdot)
  const model::VecQ* qdot = nullptr;
  const model::VecQ* s = nullptr;   // sliding signal at the sample (4.3)
  const model::VecQ* a = nullptr;   // a = dv/dt at the sample
  const model::MatQP* Y = nullptr;  // regressor Y(q, qdot, v, a)
  const model::MatXQ* J = nullptr;
  const model::VecQ* K = nullptr;         // diagonal of K in (4.6)
  double k_coupling = 0.0;                // k_r + k_J: the velocity gain of -J^T taubar on J qdot
  const model::VecQ* tau_base = nullptr;  // the law with u = delta = 0
  bool robust = false;                    // solve for u (4.10)
  double gamma = 0.0, epsilon = 0.0;
  bool disturbance = false;  // solve for delta (4.20)
  double eta = 0.0, varepsilon = 0.0;
  double observer_gain = 0.0;  // per period, in [0, 1): 0 = no residual-force observer
};

struct ImplicitStepOutput {
  model::VecQ tau;                              // the torque to hold over the period
  model::VecQ s_next;                           // predicted s at the end of the period
  model::VecP u;                                // (4.10) at s+
  model::VecX delta;                            // (4.20) at s+
  LayerResult robust_layer, disturbance_layer;  // inside: ||sigma+|| <= layer width
  int sweeps = 0;     // block Gauss-Seidel sweeps between the two terms (0: both inside their layers, one solve)
  model::VecQ f_hat;  // residual force the prediction carries (observer), Nm
};

// Workspace for one law (fixed capacity: solve() never allocates).
class ImplicitStep {
 public:
  // False (and out untouched but for f_hat) when the prediction model's M0 + h B0 is not positive
  // definite at this state (a physically inconsistent Theta, e.g. ATSBT's initial estimate of a
  // minimal parameter set): the caller then holds the explicit law for this period.
  [[nodiscard]] bool solve(const ImplicitStepInput& in, ImplicitStepOutput& out) noexcept;
  // The torque actually held over the period that solve() just prepared (after limits or a
  // supervisor's changes): the observer compares the next measured qdot with its effect.
  void applied(const model::VecQ& tau, double h) noexcept;
  // Forget the warm start, the observer's estimate and its pending prediction.
  void reset() noexcept {
    u_warm_.resize(0);
    d_warm_.resize(0);
    f_hat_.resize(0);
    have_pred_ = false;
    pending_ = false;
  }

 private:
  // The residual-force observer's update from how far the last prediction missed.
  void observe(const ImplicitStepInput& in) noexcept;
  // Outside a layer (or set-valued): W z* = rhs, then the two ball inclusions by sweep().
  bool solve_with_surfaces(const ImplicitStepInput& in, const model::VecQ& rhs, bool use_u, bool use_d, model::VecQ& z,
                           ImplicitStepOutput& out) noexcept;
  void sweep(const ImplicitStepInput& in, const model::VecP& sig_u_star, const model::VecX& sig_d_star, bool use_u,
             bool use_d, ImplicitStepOutput& out) noexcept;
  bool solve_inside_layers(const ImplicitStepInput& in, const model::VecQ& Ws_star, bool use_u, bool use_d,
                           ImplicitStepOutput& out) noexcept;
  model::MatQ W_, D_, Wl_;
  Eigen::LDLT<model::MatQ> ldlt_l_;
  Eigen::LDLT<model::MatQ> ldlt_;
  model::MatQP WinvY_;
  model::MatQX WinvJt_;
  model::Mat<model::kMaxParams, model::kMaxParams> Guu_;
  model::Mat<model::kMaxParams, model::kMaxTask> Gud_;
  model::Mat<model::kMaxTask, model::kMaxTask> Gdd_;
  Eigen::SelfAdjointEigenSolver<model::Mat<model::kMaxParams, model::kMaxParams>> eig_u_;
  Eigen::SelfAdjointEigenSolver<model::Mat<model::kMaxTask, model::kMaxTask>> eig_d_;
  model::VecP u_warm_;
  model::VecX d_warm_;
  // Residual-force observer: the last period's A = M0 + h B0, qdot, f_hat - n0 and held torque,
  // with which the next solve compares the measured qdot in force units.
  model::MatQ A_;
  model::VecQ f_hat_, qdot_prev_, fr_prev_, tau_prev_;
  bool pending_ = false, have_pred_ = false;
};

}  // namespace teleop::control
