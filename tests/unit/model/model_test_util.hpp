// Helpers shared by the model tests: evaluate a model into plain Eigen matrices and draw
// configurations away from the (theta, phi) singularity.
#pragma once

#include <random>
#include <string>

#include <Eigen/Dense>

#include "teleop/model/model.hpp"
#include "teleop/model/presets.hpp"

namespace teleop::model::test {

struct Eval {
  Eigen::VectorXd h, G, Kq, Bqdot;
  Eigen::MatrixXd J, Jdot, M, C, B, Y;
};

inline Eval evaluate(const Model& m, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                     const Eigen::VectorXd* v = nullptr, const Eigen::VectorXd* a = nullptr) {
  Data d = m.make_data();
  const VecQ qq = q, qqd = qd;
  if (v != nullptr && a != nullptr) {
    m.compute_regressor(d, qq, qqd, VecQ(*v), VecQ(*a));
  } else {
    m.compute_dynamics(d, qq, qqd);
  }
  Eval e{d.h, d.G, d.Kq, d.Bqdot, d.J, d.Jdot, d.M, d.C, d.B, d.Y};
  return e;
}

// Spatial PCC models in the (theta, phi) chart: keep |theta| away from 0 where phi is
// undefined; other models (spatial2_sim_cv's bend vectors included) get uniform angles.
inline bool is_spatial_pcc(const std::string& preset) { return preset == "spatial2_sim"; }
inline bool is_fem(const std::string& preset) { return preset == "fem3_sim"; }

inline Eigen::VectorXd random_q(const std::string& preset, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = (is_fem(preset) ? 0.3 : 1.5) * u(rng);
  if (is_spatial_pcc(preset)) {
    for (int i = 0; i < n; i += 2) q[i] = (0.3 + 1.2 * std::abs(u(rng))) * (u(rng) < 0 ? -1.0 : 1.0);
  }
  return q;
}

inline Eigen::VectorXd random_v(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

}  // namespace teleop::model::test
