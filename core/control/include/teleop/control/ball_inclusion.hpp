// The implicit (backward-Euler) evaluation of one boundary-layer robust term of RTSBT,
// (4.10) or (4.20), over a held control period (Acary & Brogliato 2010):
//   lam = -gamma sigma / max(||sigma||, eps),   sigma = sigma_star + G lam,
// with G = h B^T W^-1 B symmetric positive semidefinite (how lam moves its own argument
// within the step). eps = 0 is the set-valued law lam in -gamma Sgn(sigma). The inclusion is
// maximal monotone, so the solution is unique; in the eigenbasis of G it is
//   lam = -gamma V diag(1 / (r + gamma g_i)) V^T sigma_star,   r = max(eps, r*),
// r* the root of ||(r I + gamma G)^-1 sigma_star|| = 1 (a trust-region secular equation,
// solved by Newton on 1/||.|| - 1, which converges monotonically from below).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "teleop/model/types.hpp"

namespace teleop::control {

struct BallInclusionResult {
  double r = 0.0;      // max(eps, ||sigma||): the layer width used, or the implicit ||sigma||
  bool inside = true;  // ||sigma|| <= eps (reaching: sigma = 0 when eps = 0)
  int iterations = 0;  // Newton iterations on the secular equation
};

// eig: eigendecomposition of G (computed once per tick; sigma_star may change between calls).
// Writes lam and sigma (the implicit argument ||sigma|| the term sees at the end of the step).
template <int Max>
[[nodiscard]] BallInclusionResult solve_ball_inclusion(const Eigen::SelfAdjointEigenSolver<model::Mat<Max, Max>>& eig,
                                                       const model::Vec<Max>& sigma_star, double gamma, double eps,
                                                       model::Vec<Max>& lam, model::Vec<Max>& sigma) noexcept {
  BallInclusionResult res;
  const auto& V = eig.eigenvectors();
  const auto& g = eig.eigenvalues();
  const Eigen::Index k = sigma_star.size();
  model::Vec<Max> c(k), a(k);
  c.noalias() = V.transpose() * sigma_star;
  for (Eigen::Index i = 0; i < k; ++i) a[i] = gamma * std::max(g[i], 0.0);
  const double cn = c.norm();
  if (!(gamma > 0.0) || cn == 0.0) {
    lam.setZero(k);
    sigma = sigma_star;
    res.r = std::max(eps, cn);
    res.inside = cn <= eps;
    return res;
  }
  // F(r) = ||c_i / (r + a_i)||, decreasing; F(cn) <= 1 because a >= 0, so r* <= cn.
  auto F = [&](double r, double* dF) {
    double f2 = 0.0, d3 = 0.0;
    for (Eigen::Index i = 0; i < k; ++i) {
      const double w = 1.0 / (r + a[i]);
      const double t = c[i] * c[i] * w * w;
      f2 += t;
      d3 += t * w;
    }
    const double f = std::sqrt(f2);
    if (dF) *dF = -d3 / f;
    return f;
  };
  // A floor relative to ||sigma*|| keeps 1/(r + a_i) finite along directions G does not reach
  // (sigma* has no component there, up to rounding).
  double r = std::max(eps, 1e-13 * cn);
  double dF = 0.0;
  double f = F(r, &dF);
  if (f > 1.0) {
    res.inside = false;
    for (int it = 0; it < 60; ++it) {
      // Newton on 1/F(r) - 1 (nearly linear in r): r <- r + F (1 - F) / F'.
      const double step = f * (1.0 - f) / dF;
      const double rn = std::min(r + step, cn);
      res.iterations = it + 1;
      const bool done = !(rn > r) || std::abs(rn - r) <= 1e-15 * rn;
      r = rn;
      f = F(r, &dF);
      if (done || std::abs(f - 1.0) <= 1e-14) break;
    }
  }
  res.r = r;
  model::Vec<Max> wl(k), ws(k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const double w = 1.0 / (r + a[i]);
    wl[i] = -gamma * c[i] * w;
    ws[i] = c[i] * r * w;
  }
  lam.noalias() = V * wl;
  sigma.noalias() = V * ws;
  return res;
}

}  // namespace teleop::control
