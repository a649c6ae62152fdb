// The one interface every robot (rigid leader, PCC soft follower, FEM plant) implements.
// Pinocchio-style: a Model is immutable (parameters, geometry); all results and scratch
// live in a Data workspace made once by make_data(). compute_*() never allocate.
#pragma once

#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "teleop/model/types.hpp"

namespace teleop::model {

// Results of one evaluation. Sizes are set once by Model::make_data().
struct Data {
  VecX h;      // tip position h(q), world frame, metres
  MatXQ J;     // dh/dq
  MatXQ Jdot;  // d/dt J along qdot
  MatQ M;      // inertia matrix M(q)
  MatQ C;      // Coriolis matrix from Christoffel symbols: Mdot - 2C skew
  VecQ G;      // gravity torque G(q)
  VecQ Kq;     // elastic torque K q
  MatQ B;      // damping matrix B(q)
  VecQ Bqdot;  // B(q) qdot
  MatQP Y;     // regressor Y(q, qdot, v, a) Theta = M a + (C + B) v + K q + G
  // Model-specific scratch (quadrature buffers, partial transforms), owned here so
  // that a const Model can be shared between threads with one Data each.
  struct Scratch {
    virtual ~Scratch() = default;
  };
  std::unique_ptr<Scratch> scratch;
};

class Model {
 public:
  virtual ~Model() = default;

  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] virtual int dof() const = 0;
  [[nodiscard]] virtual int task_dim() const = 0;
  // Number of bodies a point can sit on (segments of a soft robot, links of an arm).
  [[nodiscard]] virtual int num_bodies() const = 0;

  // Theta: the parameters the regressor is linear in, with their names.
  [[nodiscard]] virtual int num_params() const = 0;
  [[nodiscard]] virtual std::span<const std::string> param_names() const = 0;
  [[nodiscard]] virtual VecP params() const = 0;
  // The same robot with other parameter values (truth vs nominal Theta^0).
  [[nodiscard]] virtual std::unique_ptr<Model> with_params(const VecP& theta) const = 0;

  // A workspace sized for this model (allocates: call once, at start-up).
  [[nodiscard]] virtual Data make_data() const = 0;

  // h, J, Jdot.
  virtual void compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const = 0;
  // Kinematics plus M, C, G, Kq, B, Bqdot.
  virtual void compute_dynamics(Data& d, const VecQ& q, const VecQ& qdot) const = 0;
  // d.Y such that Y Theta = M a + (C(q, qdot) + B(q)) v + K q + G(q).
  virtual void compute_regressor(Data& d, const VecQ& q, const VecQ& qdot, const VecQ& v, const VecQ& a) const = 0;

  // Position of a point on body i (0-based) at arc fraction s in [0, 1], and its
  // Jacobian d p / d q (task_dim x dof). Used by collision avoidance (App. A.4).
  virtual void body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const = 0;

  // Potential energy P(q), gravity plus elastic: G = dP/dq (gravity part) and K q = the
  // elastic part's gradient. For energy checks; NaN when a model does not provide it.
  [[nodiscard]] virtual double potential_energy(const VecQ& q) const {
    (void)q;
    return std::numeric_limits<double>::quiet_NaN();
  }

  // body_point plus Jpdot = d/dt Jp along qdot (for d/dt of collision-avoidance sub-tasks).
  // This default differentiates body_point numerically along qdot (no allocation); the
  // models in core/model override it with the exact derivative.
  virtual void body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                               MatXQ& Jpdot) const {
    body_point(q, body, s, p, Jp);
    const double qn = qdot.norm();
    Jpdot.setZero(Jp.rows(), Jp.cols());
    if (qn == 0.0) return;
    const double step = 1e-6 / qn;
    VecX pp, pm;
    MatXQ jpp, jpm;
    body_point(q + step * qdot, body, s, pp, jpp);
    body_point(q - step * qdot, body, s, pm, jpm);
    Jpdot = (jpp - jpm) / (2.0 * step);
  }
};

// Argument check for the boundary (start-up, config, tools): empty when q and qdot fit the
// model, else one message such as "wrong argument size for q: expected 4, got 3".
[[nodiscard]] inline std::string check_sizes(const Model& m, Eigen::Index q_size, Eigen::Index qdot_size) {
  if (q_size != m.dof()) {
    return "wrong argument size for q: expected " + std::to_string(m.dof()) + ", got " + std::to_string(q_size);
  }
  if (qdot_size != m.dof()) {
    return "wrong argument size for qdot: expected " + std::to_string(m.dof()) + ", got " + std::to_string(qdot_size);
  }
  return {};
}

}  // namespace teleop::model
