#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Dense>
#include <stdexcept>

#include "planar_arm.hpp"
#include "teleop/control/sides.hpp"
#include "teleop/control/task_space_law.hpp"
#include "teleop/model/presets.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop;
using model::VecP;
using model::VecQ;
using model::VecX;

namespace {
teleop::testing::PlanarArm follower_arm() {
  return teleop::testing::PlanarArm({0.5, 0.4, 0.3}, {1.0, 0.8, 0.6}, 0.4, 0.25, 9.81);
}

control::LawParams base_params(const model::Model& m) {
  control::LawParams p;
  p.lambda = 1.4;
  p.k_r = 1.0;
  p.k_J = 0.1;
  p.K = VecQ::Constant(m.dof(), 2.5);
  p.theta0 = m.params() * 1.2;
  p.robust.gamma = 1.0;
  p.robust.epsilon = 0.01;
  return p;
}

control::SubtaskParams all_subtasks(const model::Model& m) {
  control::SubtaskParams s;
  s.posture.enabled = true;
  s.posture.gain = 0.7;
  s.posture.q_rest = VecQ::Constant(m.dof(), 0.2);
  s.collision.enabled = true;
  s.collision.gain = 0.01;
  s.collision.r = 0.1;
  s.collision.R = 0.8;
  VecX o(2);
  o << 0.6, 0.5;
  s.collision.obstacles.push_back(o);
  s.collision.points = {{2, 1.0, "tip"}, {1, 0.5, "mid"}, {1, 0.0, "base2"}};
  s.curvature.enabled = true;
  s.curvature.gain = 0.05;
  s.curvature.limits = {{0, -1.5, 1.5}, {1, -2.0, 2.0}, {2, -1.7, 1.7}};
  return s;
}

control::RemoteState remote_at(double t) {
  control::RemoteState r;
  r.X = VecX::Zero(2);  // sized and filled at once: no uninitialised temporary for -Wuninitialized
  r.Xdot = VecX::Zero(2);
  r.X << 0.6 + 0.1 * t, 0.7 - 0.05 * t;
  r.Xdot << 0.1, -0.05;
  return r;
}

VecQ q_at(double t) {
  VecQ q(3);
  q << 0.3 + 0.4 * t - 0.3 * t * t, 0.5 - 0.2 * t + 0.1 * t * t, -0.4 + 0.6 * t;
  return q;
}
VecQ qd_at(double t) {
  VecQ qd(3);
  qd << 0.4 - 0.6 * t, -0.2 + 0.2 * t, 0.6;
  return qd;
}
}  // namespace

// Corrected (4.3): J s = Xdot - lambda e, the identity Cor. 4.1.2 uses.
TEST(SlidingSignal, TaskSpaceProjectionIsXdotMinusLambdaE) {
  const auto arm = follower_arm();
  control::TaskSpaceLaw law(arm, base_params(arm), all_subtasks(arm));
  const auto& o = law.step(q_at(0.1), qd_at(0.1), remote_at(0.1), 1e-3);
  ASSERT_FALSE(o.pinv.damped);
  EXPECT_LT((o.Js - (o.Xdot - 1.4 * o.e)).norm(), 1e-10);
  EXPECT_GT(o.psi.norm(), 0.0);
}

// a must be the exact time derivative of v (analytic d/dt J^+ and d/dt[(I - J^+J) psi]).
TEST(SlidingSignal, AccelerationIsTimeDerivativeOfV) {
  const auto arm = follower_arm();
  control::TaskSpaceLaw law(arm, base_params(arm), all_subtasks(arm));
  const double t = 0.2, h = 1e-5;
  const VecQ a = law.step(q_at(t), qd_at(t), remote_at(t), 1e-3).a;
  const VecQ vp = law.step(q_at(t + h), qd_at(t + h), remote_at(t + h), 1e-3).v;
  const VecQ vm = law.step(q_at(t - h), qd_at(t - h), remote_at(t - h), 1e-3).v;
  const VecQ fd = (vp - vm) / (2 * h);
  EXPECT_LT((a - fd).norm(), 1e-5 * (1 + a.norm())) << "a=" << a.transpose() << " fd=" << fd.transpose();
}

TEST(SlidingSignal, LeaderHasNoNullSpaceTermAndSquareInverse) {
  teleop::testing::PlanarArm leader({1.0, 0.8}, {1.0, 1.0}, 0.0, 0.0);
  control::TaskSpaceLaw law(leader, base_params(leader));
  VecQ q(2), qd(2);
  q << 0.3, 0.9;
  qd << 0.1, -0.2;
  const auto& o = law.step(q, qd, remote_at(0.0), 1e-3);
  model::Data d = leader.make_data();
  leader.compute_kinematics(d, q, qd);
  const Eigen::Matrix2d jinv = Eigen::Matrix2d(d.J).inverse();
  EXPECT_LT((o.v - jinv * (1.4 * o.e)).norm(), 1e-10);
}

// The torque is exactly (4.6) + corrected (4.19): Y Theta_hat - K s - J^T taubar + J^T(delta - w0).
TEST(Torque, MatchesEquationTermByTerm) {
  const auto arm = follower_arm();
  auto p = base_params(arm);
  p.discretization = control::Discretization::kExplicit;  // the law at the sample, as written
  p.disturbance.enabled = true;
  p.disturbance.eta = 2.0;
  p.disturbance.varepsilon = 0.01;
  p.disturbance.w0 = VecX::Constant(2, 0.3);
  control::TaskSpaceLaw law(arm, p, all_subtasks(arm));
  const auto& o = law.step(q_at(0.3), qd_at(0.3), remote_at(0.3), 1e-3);
  model::Data d = arm.make_data();
  arm.compute_kinematics(d, q_at(0.3), qd_at(0.3));
  arm.compute_regressor(d, q_at(0.3), qd_at(0.3), o.v, o.a);
  const VecX taubar = 1.0 * (-1.4 * o.e + o.Xdot) - 0.1 * o.edot;
  VecQ tau = d.Y * o.theta_hat - 2.5 * o.s - d.J.transpose() * taubar + d.J.transpose() * (o.delta - p.disturbance.w0);
  EXPECT_LT((tau - o.tau).norm(), 1e-10);
  EXPECT_LT((o.taubar - taubar).norm(), 1e-12);
  // delta opposes J s (the corrected sign)
  EXPECT_LT(o.delta.dot(o.Js), 0.0);
  EXPECT_LE(o.u.norm(), p.robust.gamma + 1e-12);
}

TEST(Adaptive, EstimateIntegratesMinusGammaYtS) {
  const auto arm = follower_arm();
  auto p = base_params(arm);
  p.kind = control::LawKind::kAdaptive;
  p.adaptive.gamma_diag = VecP::Constant(arm.num_params(), 5.0);
  control::TaskSpaceLaw law(arm, p);
  const double dt = 1e-3;
  const auto o1 = law.step(q_at(0.1), qd_at(0.1), remote_at(0.1), dt);
  EXPECT_LT((o1.theta_hat - p.theta0).norm(), 1e-15);
  model::Data d = arm.make_data();
  arm.compute_regressor(d, q_at(0.1), qd_at(0.1), o1.v, o1.a);
  const VecP expected = p.theta0 - dt * 5.0 * (d.Y.transpose() * o1.s);
  const auto& o2 = law.step(q_at(0.2), qd_at(0.2), remote_at(0.2), dt);
  EXPECT_LT((o2.theta_hat - expected).norm(), 1e-12);
  EXPECT_EQ(o2.u.norm(), 0.0);
}

TEST(TaskSpaceLaw, StepAllocatesNothing) {
  const auto arm = follower_arm();
  auto p = base_params(arm);
  p.disturbance.enabled = true;
  p.disturbance.eta = 2.0;
  p.limits.tau_max = 5.0;
  p.limits.rate_max_per_s = 1000.0;
  control::FollowerSide side(arm, p, all_subtasks(arm));
  control::StateMsg msg;
  msg.X = remote_at(0).X;
  msg.Xdot = remote_at(0).Xdot;
  (void)side.step(0.0, q_at(0), qd_at(0), msg, 1e-3);
  teleop::testing::AllocationScope scope;
  double acc = 0;
  for (int k = 1; k < 100; ++k) acc += side.step(k * 1e-3, q_at(k * 1e-3), qd_at(k * 1e-3), msg, 1e-3).tau[0];
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
}

TEST(TaskSpaceLaw, BadParametersNameTheField) {
  const auto arm = follower_arm();
  auto p = base_params(arm);
  p.K = VecQ::Constant(2, 1.0);
  try {
    control::TaskSpaceLaw law(arm, p);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("control.K"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected 3, got 2"), std::string::npos) << e.what();
  }
  teleop::testing::PlanarArm leader({1.0, 0.8}, {1.0, 1.0}, 0.0, 0.0);
  EXPECT_THROW(control::TaskSpaceLaw(leader, base_params(leader), all_subtasks(leader)), std::invalid_argument);
}

// NaN and infinity fail every range check (a NaN compares false both ways): found by the
// scenario fuzz target, a theta0 entry of .nan loaded and reached the law.
TEST(TaskSpaceLaw, NonFiniteParametersAreRefusedNamingTheField) {
  const auto arm = follower_arm();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto refused = [&](const char* field, auto&& mutate) {
    for (const double bad : {nan, inf}) {
      auto p = base_params(arm);
      mutate(p, bad);
      try {
        control::TaskSpaceLaw law(arm, p);
        ADD_FAILURE() << field << " = " << bad << " accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(std::string("control.") + field + ":"), std::string::npos) << e.what();
      }
    }
  };
  refused("theta0", [](control::LawParams& p, double v) { p.theta0[0] = v; });
  refused("K", [](control::LawParams& p, double v) { p.K[1] = v; });
  refused("lambda", [](control::LawParams& p, double v) { p.lambda = v; });
  refused("k_r", [](control::LawParams& p, double v) { p.k_r = v; });
  refused("k_J", [](control::LawParams& p, double v) { p.k_J = v; });
  refused("robust.gamma", [](control::LawParams& p, double v) { p.robust.gamma = v; });
}

// K_sampled_cap lowers K only where the inertia at Theta^0 is too small for the tick
// (phi of a nearly straight spatial PCC segment), leaves it alone elsewhere, and costs no
// allocation in the step.
TEST(TaskSpaceLaw, SampledGainCapLowersKOnlyWhereTheInertiaVanishes) {
  auto m = model::make_preset("spatial2_sim");
  control::LawParams p = base_params(*m);
  p.theta0 = m->params();
  p.theta0[0] *= 1.25;  // m_1^0 != m_1 (the cap uses Theta^0, not the truth)
  p.K_sampled_cap = 0.5;
  const double dt = 1e-3;
  control::TaskSpaceLaw law(*m, p);
  VecQ q(4), qdot = VecQ::Zero(4);
  q << 0.5, -0.3, 0.05, 0.5;  // theta_2 = 0.05: M_44 ~ 1e-4 kg m^2
  control::RemoteState r;
  r.X = VecX::Zero(3);
  r.Xdot = VecX::Zero(3);
  auto nominal = m->with_params(p.theta0);
  model::Data d = nominal->make_data();
  nominal->compute_dynamics(d, q, qdot);
  std::uint64_t allocs = 0;
  {
    (void)law.step(q, qdot, r, dt);
    teleop::testing::AllocationScope scope;
    const auto& o = law.step(q, qdot, r, dt);
    allocs = scope.count();
    EXPECT_NEAR(o.K_applied[3], 0.5 * d.M(3, 3) / dt, 1e-12);
    EXPECT_LT(o.K_applied[3], 0.1 * p.K[3]);
    EXPECT_DOUBLE_EQ(o.K_applied[0], p.K[0]);  // M_11 ~ 1 kg m^2: far from the limit
  }
  EXPECT_EQ(allocs, 0u);
  p.K_sampled_cap = 0.0;
  control::TaskSpaceLaw plain(*m, p);
  EXPECT_EQ(plain.step(q, qdot, r, dt).K_applied, p.K);
  p.K_sampled_cap = -1.0;
  EXPECT_THROW(control::TaskSpaceLaw(*m, p), std::invalid_argument);
}
