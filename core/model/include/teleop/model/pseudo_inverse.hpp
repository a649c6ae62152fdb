// Damped pseudo-inverse J^+ and its exact time derivative, for task-space control of
// redundant (soft follower) and square (rigid leader) Jacobians.
//
// J^+ = J^T (J J^T + mu^2 I)^-1 with a damping that is zero away from singularities and
// grows smoothly as the Gram determinant det(J J^T) falls below w0^2:
//   mu^2 = mu_max^2 (1 - det/w0^2)^2  for det < w0^2, else 0.
// Damping on the determinant (not its square root) keeps mu^2 C^1 and its derivative
// free of 1/sqrt(det) near rank loss, so d/dt J^+ stays analytic and bounded. Where
// mu = 0 this is the exact Moore-Penrose inverse (J J^+ = I).
#pragma once

#include <Eigen/LU>
#include <algorithm>

#include "teleop/model/types.hpp"

namespace teleop::model {

struct PinvOptions {
  double det_threshold = 1e-4;  // w0^2: Gram determinant below which damping starts
  double mu_max = 1e-2;         // damping at an exact singularity
};

struct PinvResult {
  double det = 0.0;     // det(J J^T)
  double mu2 = 0.0;     // damping actually applied
  bool damped = false;  // true when mu2 > 0 (J J^+ != I)
};

namespace detail {
// adj(A) for the (at most 3x3) Gram matrix: d det(A)/dt = tr(adj(A) Adot).
template <class Mat>
inline void adjugate(const Mat& a, Mat& adj) {
  const auto n = a.rows();
  adj.resize(n, n);
  if (n == 1) {
    adj(0, 0) = 1.0;
  } else if (n == 2) {
    adj << a(1, 1), -a(0, 1), -a(1, 0), a(0, 0);
  } else {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
        adj(i, j) = a(r0, c0) * a(r1, c1) - a(r0, c1) * a(r1, c0);
      }
    }
  }
}

// The computation on m x m task-space matrices of type Mat. Fixed 2x2 for planar task spaces:
// closed-form determinant and inverse, no factorisation set-up. Dynamic otherwise (3-D), where
// inverse() goes through an LU factorisation: kept as validated, since the shipped spatial
// scenarios' claims are sensitive to the last bit (docs/model.md) and a fixed 3x3 changes it.
template <class Mat>
inline PinvResult damped_pinv_impl(const MatXQ& j, const MatXQ& jdot, const PinvOptions& opt, MatQX& jpinv,
                                   MatQX& jpinv_dot) {
  Mat a;
  a.noalias() = j * j.transpose();
  Mat adot;
  adot.noalias() = jdot * j.transpose();
  adot += adot.transpose().eval();
  Mat adj;
  adjugate(a, adj);
  PinvResult r;
  r.det = a.determinant();
  double mu2dot = 0.0;
  if (r.det < opt.det_threshold) {
    const double ratio = 1.0 - std::max(r.det, 0.0) / opt.det_threshold;
    const double ddet = (adj * adot).trace();
    r.mu2 = opt.mu_max * opt.mu_max * ratio * ratio;
    mu2dot = r.det > 0.0 ? -2.0 * opt.mu_max * opt.mu_max * ratio * ddet / opt.det_threshold : 0.0;
    r.damped = r.mu2 > 0.0;
  }
  Mat b = a;
  b.diagonal().array() += r.mu2;
  Mat binv;
  binv = b.inverse();
  jpinv.noalias() = j.transpose() * binv;
  Mat bdot = adot;
  bdot.diagonal().array() += mu2dot;
  Mat tmp;
  tmp.noalias() = binv * bdot * binv;
  jpinv_dot.noalias() = jdot.transpose() * binv;
  jpinv_dot.noalias() -= j.transpose() * tmp;
  return r;
}
}  // namespace detail

// Writes J^+ into jpinv and d/dt J^+ into jpinv_dot (both dof x task). No allocation.
inline PinvResult damped_pinv(const MatXQ& j, const MatXQ& jdot, const PinvOptions& opt, MatQX& jpinv,
                              MatQX& jpinv_dot) {
  if (j.rows() == 2) return detail::damped_pinv_impl<Eigen::Matrix2d>(j, jdot, opt, jpinv, jpinv_dot);
  return detail::damped_pinv_impl<MatX>(j, jdot, opt, jpinv, jpinv_dot);
}

}  // namespace teleop::model
