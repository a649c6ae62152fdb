// Closed-loop checks of the laws on the test arms, integrated finely (control every
// 0.1 ms) so the continuous-time claims of Ch. 4.3 are what is being tested.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "planar_arm.hpp"
#include "teleop/control/sides.hpp"

using namespace teleop;
using model::VecQ;
using model::VecX;

namespace {
struct Plant {
  const model::Model& m;
  model::Data d;
  VecQ q, qd;
  Plant(const model::Model& mm, VecQ q0) : m(mm), d(mm.make_data()), q(q0), qd(VecQ::Zero(q0.size())) {}
  void step(const VecQ& tau, const VecX& f_tip, double dt) {
    m.compute_dynamics(d, q, qd);
    VecQ rhs = tau + d.J.transpose() * f_tip - d.C * qd - d.Bqdot - d.Kq - d.G;
    VecQ qdd = d.M.ldlt().solve(rhs);
    qd += dt * qdd;
    q += dt * qd;
  }
};

struct PairRun {
  double final_sync = 0, max_u = 0, max_delta = 0;
  bool robust_inside_tail = true, dist_inside_tail = true;
};

PairRun run_pair(bool true_params, double gamma, bool disturbance, double t_end) {
  teleop::testing::PlanarArm leader({1.0, 0.8}, {1.0, 1.0}, 0.0, 0.0);
  teleop::testing::PlanarArm follower({0.7, 0.6, 0.5}, {1.0, 0.8, 0.6}, 0.4, 0.25, 9.81);
  auto lp = control::LawParams{};
  lp.lambda = 1.4;
  lp.k_r = 1.0;
  lp.k_J = 0.1;
  lp.K = VecQ::Constant(2, 2.5);
  lp.theta0 = true_params ? leader.params() : leader.params() * 0.5;
  lp.robust.gamma = gamma;
  lp.robust.epsilon = 0.01;
  auto fp = lp;
  fp.K = VecQ::Constant(3, 2.5);
  fp.theta0 = true_params ? follower.params() : follower.params() * 1.3;
  if (disturbance) {
    fp.disturbance.enabled = true;
    fp.disturbance.eta = 2.0;
    fp.disturbance.varepsilon = 0.01;
  }
  control::SubtaskParams sub;
  sub.posture.enabled = true;
  sub.posture.gain = 0.5;
  sub.posture.q_rest = VecQ::Constant(3, 0.3);
  control::LeaderSide ls(leader, lp);
  control::FollowerSide fs(follower, fp, sub);
  VecQ ql(2), qf(3);
  ql << 0.4, 1.2;
  qf << 0.6, 0.3, 0.2;
  Plant pl(leader, ql), pf(follower, qf);
  const double dt = 1e-4;
  // zero delay: each side sees the other's current state
  control::StateMsg ml, mf;
  model::Data dl = leader.make_data(), df = follower.make_data();
  PairRun r;
  const int n = static_cast<int>(t_end / dt);
  for (int k = 0; k < n; ++k) {
    leader.compute_kinematics(dl, pl.q, pl.qd);
    follower.compute_kinematics(df, pf.q, pf.qd);
    ml.X = dl.h;
    ml.Xdot = dl.J * pl.qd;
    mf.X = df.h;
    mf.Xdot = df.J * pf.qd;
    const auto& ol = ls.step(k * dt, pl.q, pl.qd, mf, dt);
    const auto& of = fs.step(k * dt, pf.q, pf.qd, ml, dt);
    if (k * dt > t_end - 1.0) {
      r.max_u = std::max({r.max_u, ol.u.norm(), of.u.norm()});
      r.max_delta = std::max(r.max_delta, of.delta.norm());
      r.robust_inside_tail = r.robust_inside_tail && ol.robust_layer.inside && of.robust_layer.inside;
      r.dist_inside_tail = r.dist_inside_tail && (!disturbance || of.disturbance_layer.inside);
    }
    pl.step(ol.tau, VecX::Zero(2), dt);
    VecX w = VecX::Zero(2);
    if (disturbance) w << 0.5 * std::sin(2 * k * dt), 0.3 * std::sin(5 * k * dt);
    pf.step(of.tau, w, dt);
    r.final_sync = (ol.X - of.X).norm();
  }
  return r;
}
}  // namespace

// True parameters, zero delay: the nominal model is cancelled exactly and the tips converge.
TEST(ClosedLoop, ExactNominalCancellationConverges) {
  const PairRun r = run_pair(true, 0.0, false, 15.0);
  EXPECT_LT(r.final_sync, 1e-3);
}

// With the robust terms on and true parameters, Y^T s and J s end inside their layers
// and u, delta respect their bounds there.
TEST(ClosedLoop, RobustTermsStayInsideBoundaryLayerWithTrueParams) {
  const PairRun r = run_pair(true, 1.0, true, 15.0);
  EXPECT_LT(r.final_sync, 0.02);
  EXPECT_TRUE(r.robust_inside_tail);
  EXPECT_TRUE(r.dist_inside_tail);
  EXPECT_LE(r.max_u, 1.0 + 1e-9);
  EXPECT_LE(r.max_delta, 2.0 + 1e-9);
}

// Wrong nominal parameters: bounded, small residual error (u.u.b., Thm 4.1).
TEST(ClosedLoop, UncertainParametersStayBounded) {
  const PairRun r = run_pair(false, 1.0, false, 15.0);
  EXPECT_TRUE(std::isfinite(r.final_sync));
  EXPECT_LT(r.final_sync, 0.05);
}
