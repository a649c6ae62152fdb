// Inertia and Christoffel-Coriolis terms of a weighted point moving with the robot.
// For a term T = w/2 |J(q) qdot|^2 the Christoffel C is exactly w J^T Jdot (the Hessian
// parts cancel), so every model here is written as a sum of such points: mass points for
// translation, and "direction points" R e_k weighted by second moments for rotation
// (1/2 w^T I w = sum_k lambda_k/2 |d/dt R u_k|^2 with I = tr(S) 1 - S, S = sum lambda_k u_k u_k^T).
#pragma once

#include <array>

#include <Eigen/Core>

#include "teleop/model/types.hpp"

namespace teleop::model {

template <int Dim>
using PointColumns = std::array<Eigen::Matrix<double, Dim, 1>, kMaxDof>;

// M(0:n, 0:n) += w J^T J,  C(0:n, 0:n) += w J^T Jdot, for the first n columns.
template <int Dim>
inline void add_point_terms(MatQ& M, MatQ& C, const PointColumns<Dim>& j, const PointColumns<Dim>& jd, int n,
                            double w) noexcept {
  for (int b = 0; b < n; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    for (int a = 0; a <= b; ++a) {
      const double m = w * j[static_cast<std::size_t>(a)].dot(j[ub]);
      M(a, b) += m;
      if (a != b) M(b, a) += m;
    }
    for (int a = 0; a < n; ++a) C(a, b) += w * j[static_cast<std::size_t>(a)].dot(jd[ub]);
  }
}

// G(0:n) += -w J^T g  (potential -w g . p).
template <int Dim>
inline void add_gravity_terms(VecQ& G, const PointColumns<Dim>& j, int n, double w,
                              const Eigen::Matrix<double, Dim, 1>& g) noexcept {
  for (int a = 0; a < n; ++a) G(a) -= w * j[static_cast<std::size_t>(a)].dot(g);
}

}  // namespace teleop::model
