#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "teleop/control/robust_terms.hpp"
#include "teleop/control/torque_limits.hpp"

using namespace teleop;
using model::VecP;
using model::VecX;

TEST(RobustTerm, NormNeverExceedsGamma) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  for (int k = 0; k < 200; ++k) {
    VecP yts(4);
    const double scale = std::pow(10.0, -4 + 6 * (k % 7) / 6.0);
    for (int i = 0; i < 4; ++i) yts[i] = scale * n(rng);
    VecP u;
    (void)control::robust_parameter_term(yts, 1.5, 0.01, u);
    EXPECT_LE(u.norm(), 1.5 + 1e-12);
  }
}

// Inside the layer s^T Y (Theta~ + u) <= epsilon gamma / 4 for every ||Theta~|| <= gamma (3.3).
TEST(RobustTerm, DissipationBoundInsideBoundaryLayer) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 1);
  const double gamma = 1.0, eps = 0.01;
  for (int k = 0; k < 500; ++k) {
    VecP yts(4), dir(4);
    for (int i = 0; i < 4; ++i) {
      yts[i] = n(rng);
      dir[i] = n(rng);
    }
    yts *= (eps * (k % 100) / 100.0) / yts.norm();
    VecP u;
    const auto r = control::robust_parameter_term(yts, gamma, eps, u);
    ASSERT_TRUE(r.inside);
    const VecP worst = gamma * yts / std::max(yts.norm(), 1e-300);  // maximises yts.Theta~
    const VecP any = gamma * dir / dir.norm();
    EXPECT_LE(yts.dot(worst + u), eps * gamma / 4 + 1e-15);
    EXPECT_LE(yts.dot(any + u), eps * gamma / 4 + 1e-15);
  }
}

TEST(RobustTerm, OutsideLayerIsUnitDirectionTimesGamma) {
  VecP yts(2);
  yts << 3.0, 4.0;
  VecP u;
  const auto r = control::robust_parameter_term(yts, 2.0, 0.1, u);
  EXPECT_FALSE(r.inside);
  EXPECT_NEAR(u[0], -1.2, 1e-12);
  EXPECT_NEAR(u[1], -1.6, 1e-12);
}

// (4.20) with the corrected sign: s^T J^T (w~ + delta) <= varepsilon eta / 4 for ||w~|| <= eta.
TEST(DisturbanceTerm, DominatesAnyBoundedDisturbance) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  const double eta = 2.0, ve = 0.01;
  for (int k = 0; k < 500; ++k) {
    VecX js(3), w(3);
    for (int i = 0; i < 3; ++i) {
      js[i] = n(rng);
      w[i] = n(rng);
    }
    js *= std::pow(10.0, -4 + 4 * (k % 9) / 8.0) / js.norm();
    w *= eta * (k % 10) / 10.0 / w.norm();
    VecX d;
    const auto r = control::disturbance_term(js, eta, ve, d);
    EXPECT_LE(d.norm(), eta + 1e-12);
    EXPECT_LE(js.dot(w + d), ve * eta / 4 + 1e-15) << "inside=" << r.inside;
  }
}

TEST(TorqueLimits, SaturatesAndRateLimits) {
  control::TorqueLimits lim;
  lim.tau_max = 1.0;
  lim.rate_max_per_s = 100.0;
  model::VecQ prev = model::VecQ::Zero(2), tau(2);
  tau << 5.0, -0.05;
  auto st = control::apply_torque_limits(lim, 1e-3, true, prev, tau);
  EXPECT_TRUE(st.rate_limited);
  EXPECT_NEAR(tau[0], 0.1, 1e-12);
  EXPECT_NEAR(tau[1], -0.05, 1e-12);
  model::VecQ big(2);
  big << 5.0, -5.0;
  for (int i = 0; i < 20; ++i) {
    model::VecQ t = big;
    st = control::apply_torque_limits(lim, 1e-3, true, prev, t);
  }
  EXPECT_TRUE(st.saturated);
  EXPECT_DOUBLE_EQ(prev[0], 1.0);
  EXPECT_DOUBLE_EQ(prev[1], -1.0);
}
