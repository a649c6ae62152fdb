// The rigid leaders: the corrected A.3 closed form, its two Theta sets, and the 4.5
// elbow's base orientation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "model_test_util.hpp"

using namespace teleop::model;
using namespace teleop::model::test;
using std::numbers::pi;

TEST(Elbow2, MassMatrixIsTheCorrectedA3ClosedForm) {
  const auto p = elbow2_exp_params();
  const Elbow2 m("e", p);
  const double l1 = p.length[0], l2 = p.length[1], m1 = p.mass[0], m2 = p.mass[1];
  const double i1 = p.inertia[0], i2 = p.inertia[1];
  Eigen::VectorXd q(2), qd(2);
  q << 0.4, -1.1;
  qd << 0.7, -0.3;
  const auto e = evaluate(m, q, qd);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  const double m11 = 0.25 * m1 * l1 * l1 + m2 * (l1 * l1 + 0.25 * l2 * l2 + l1 * l2 * c2) + i1 + i2;
  const double m12 = m2 * (0.25 * l2 * l2 + 0.5 * l1 * l2 * c2) + i2;  // the 0.5 A.3 drops
  const double m22 = 0.25 * m2 * l2 * l2 + i2;
  EXPECT_NEAR(e.M(0, 0), m11, 1e-15);
  EXPECT_NEAR(e.M(0, 1), m12, 1e-15);
  EXPECT_NEAR(e.M(1, 0), m12, 1e-15);
  EXPECT_NEAR(e.M(1, 1), m22, 1e-15);
  const double h = 0.5 * m2 * l1 * l2 * s2;
  EXPECT_NEAR(e.C(0, 0), -h * qd[1], 1e-15);
  EXPECT_NEAR(e.C(0, 1), -h * (qd[0] + qd[1]), 1e-15);
  EXPECT_NEAR(e.C(1, 0), h * qd[0], 1e-15);  // printed as "M_m21"
  EXPECT_NEAR(e.C(1, 1), 0.0, 1e-15);
  // A.3's J (printed as J^T): rows x, y.
  EXPECT_NEAR(e.J(0, 0), -l1 * std::sin(q[0]) - l2 * std::sin(q[0] + q[1]), 1e-15);
  EXPECT_NEAR(e.J(1, 1), l2 * std::cos(q[0] + q[1]), 1e-15);
}

TEST(Elbow2, MinimalRegressorIsTheCorrectedA3Rows) {
  const Elbow2 m("e", elbow2_sim_params());
  Eigen::VectorXd q(2), qd(2), v(2), a(2);
  q << -0.3, 0.9;
  qd << 0.5, -0.8;
  v << 0.2, 0.6;
  a << -0.4, 1.3;
  const auto e = evaluate(m, q, qd, &v, &a);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  Eigen::MatrixXd y(2, 3);
  y << a[0], c2 * (2 * a[0] + a[1]) - s2 * (qd[1] * v[0] + (qd[0] + qd[1]) * v[1]), a[1],  //
      0.0, c2 * a[0] + s2 * qd[0] * v[0], a[0] + a[1];
  EXPECT_LT((e.Y - y).norm(), 1e-14);
  const auto t = m.minimal_params();
  const auto p = elbow2_sim_params();
  EXPECT_NEAR(t[1], 0.5 * p.mass[1] * p.length[0] * p.length[1], 1e-15);
}

TEST(Elbow2, PhysicalAndMinimalThetaSetsGiveTheSameRobot) {
  auto p = elbow2_exp_params();
  const Elbow2 phys("p", p);
  p.theta_set = Elbow2Params::ThetaSet::Minimal;
  const Elbow2 mini("m", p);
  Eigen::VectorXd q(2), qd(2);
  q << 1.0, 0.5;
  qd << -0.2, 0.9;
  const auto a = evaluate(phys, q, qd), b = evaluate(mini, q, qd);
  EXPECT_LT((a.M - b.M).norm(), 1e-15);
  EXPECT_LT((a.C - b.C).norm(), 1e-15);
  EXPECT_EQ(phys.num_params(), 4);
  EXPECT_EQ(mini.num_params(), 3);
  EXPECT_EQ(phys.param_names()[2], "I_1");
}

TEST(Elbow3, SlenderRodsHangingDownHaveNoInertiaAboutJointOne) {
  // Both links along the joint-1 axis: q_2 = -pi/2 turns the links onto z_0.
  const Elbow3 m("e", elbow3_sim_params());
  Eigen::VectorXd q(3), qd = Eigen::VectorXd::Zero(3);
  q << 0.3, -pi / 2, 0.0;
  EXPECT_NEAR(evaluate(m, q, qd).M(0, 0), 0.0, 1e-14);
  auto p = elbow3_sim_params();
  p.link_radius = 0.02;
  const Elbow3 thick("e", p);
  const auto e = evaluate(thick, q, qd);
  EXPECT_NEAR(e.M(0, 0), 2.0 * 0.02 * 0.02 / 2.0, 1e-14);  // two cylinders m r^2 / 2
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(e.M);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
}

TEST(Elbow3, RodInertiaAboutJointTwoIsTextbook) {
  // q_3 = 0: the two rods form one 2 m line; about joint 2: m L^2/3 + (m L^2/12 + m (1.5 L)^2).
  const Elbow3 m("e", elbow3_sim_params());
  Eigen::VectorXd q(3), qd = Eigen::VectorXd::Zero(3);
  q << 0.2, 0.4, 0.0;
  EXPECT_NEAR(evaluate(m, q, qd).M(1, 1), 1.0 / 3.0 + 1.0 / 12.0 + 2.25, 1e-13);
}

TEST(Elbow3, GravityTorqueOfHorizontalArm) {
  // Base turned down, q_2 = q_3 = 0: both rods horizontal; joint 2 holds 1*9.81*(0.5 + 1.5).
  const Elbow3 m("e", elbow3_sim_params());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(3);
  EXPECT_NEAR(std::abs(evaluate(m, q, q).G[1]), 9.81 * 2.0, 1e-12);
  EXPECT_NEAR(std::abs(evaluate(m, q, q).G[2]), 9.81 * 0.5, 1e-12);
}

// SEED_NOTES 7: turned by Ry(pi), the 4.5 initial configurations start the tips ~0.17 m
// apart; unturned the arm points up, ~3.9 m away.
TEST(Elbow3, HomePointingDownStartsNearTheFollower) {
  Eigen::VectorXd qs(4), qr(3);
  qs << pi / 6, -pi / 6, pi / 12, pi / 6;
  qr << -pi / 16, pi / 3, pi / 12;
  const auto follower = make_preset("spatial2_sim");
  const auto leader = make_preset("elbow3_sim");
  const double dist = (evaluate(*leader, qr, qr).h - evaluate(*follower, qs, qs).h).norm();
  EXPECT_NEAR(dist, 0.17, 0.01);
  auto up = elbow3_sim_params();
  up.alpha_base = 0.0;
  const double dist_up = (evaluate(Elbow3("up", up), qr, qr).h - evaluate(*follower, qs, qs).h).norm();
  EXPECT_NEAR(dist_up, 3.9, 0.1);
}
