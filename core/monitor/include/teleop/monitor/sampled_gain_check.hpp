// The sampled-data premise of an explicit velocity feedback: -K s held over a period dt is a
// forward-Euler step of M sdot = -K s, stable only while every eigenvalue of dt M^-1 K is
// below 2 (docs/control.md, "Discrete time"). Beyond it the loop diverges from the first tick,
// whatever the continuous-time theorem says: a precondition of the law as it runs, like
// lambda Tbar < 1. Checked per tick because M(q) changes (a soft segment near straight has a
// small inertia). Only the explicit law has this premise; the implicit one evaluates the
// feedback at the end of the period and has none. No allocation after construction.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "teleop/model/types.hpp"

namespace teleop::monitor {

struct SampledGainCounters {
  std::uint64_t ticks = 0;     // ticks checked (an explicit law with a known K and M)
  std::uint64_t unstable = 0;  // ticks with dt lambda_max(M^-1 K) >= limit
  double max_ratio = 0.0;      // largest dt lambda_max(M^-1 K) seen
};

class SampledGainCheck {
 public:
  // k: the diagonal of K (empty: nothing to check, an implicit law); limit 2 is the Euler bound.
  SampledGainCheck(const model::VecQ& k, double dt, double limit = 2.0) : dt_(dt), limit_(limit) {
    sqrt_k_ = k.cwiseMax(0.0).cwiseSqrt();
  }

  // M of this tick; returns true while the premise fails.
  bool push(const model::MatQ& M) noexcept {
    const auto n = sqrt_k_.size();
    if (n == 0 || M.rows() != n || M.cols() != n || !M.allFinite()) return unstable_;
    llt_.compute(M);
    if (llt_.info() != Eigen::Success) return unstable_;
    // A = D M^-1 D with D = diag(sqrt(k)): symmetric, same eigenvalues as M^-1 K.
    work_ = sqrt_k_.asDiagonal();
    llt_.solveInPlace(work_);
    work_ = sqrt_k_.asDiagonal() * work_;
    eig_.compute(work_, Eigen::EigenvaluesOnly);
    if (eig_.info() != Eigen::Success) return unstable_;
    const double ratio = dt_ * eig_.eigenvalues().maxCoeff();
    ++c_.ticks;
    c_.max_ratio = std::max(c_.max_ratio, ratio);
    unstable_ = ratio >= limit_;
    if (unstable_) ++c_.unstable;
    return unstable_;
  }

  [[nodiscard]] bool enabled() const noexcept { return sqrt_k_.size() > 0; }
  [[nodiscard]] bool unstable() const noexcept { return unstable_; }
  [[nodiscard]] const SampledGainCounters& counters() const noexcept { return c_; }

 private:
  double dt_, limit_;
  model::VecQ sqrt_k_;
  model::MatQ work_;
  Eigen::LLT<model::MatQ> llt_;
  Eigen::SelfAdjointEigenSolver<model::MatQ> eig_;
  SampledGainCounters c_;
  bool unstable_ = false;
};

}  // namespace teleop::monitor
