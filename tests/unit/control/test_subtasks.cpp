#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "planar_arm.hpp"
#include "teleop/control/subtasks.hpp"

using namespace teleop;
using model::VecQ;
using model::VecX;

namespace {
teleop::testing::PlanarArm arm() { return teleop::testing::PlanarArm({0.5, 0.4, 0.3}, {1.0, 0.8, 0.6}, 0.4, 0.25); }

control::SubtaskParams collision_only() {
  control::SubtaskParams s;
  s.collision.enabled = true;
  s.collision.r = 0.1;
  s.collision.R = 0.6;
  VecX o(2);
  o << 0.7, 0.5;
  s.collision.obstacles.push_back(o);
  s.collision.points = {{2, 1.0, "tip"}, {1, 1.0, "joint3"}};
  return s;
}
}  // namespace

// Moving along psi (a descent direction of f) must increase the clearance.
TEST(CollisionAvoidance, PsiIncreasesClearance) {
  const auto m = arm();
  control::NullSpaceSubtasks st(m, collision_only());
  VecQ q(3), qd = VecQ::Zero(3), psi, psid;
  q << 0.4, 0.5, 0.3;
  const auto s0 = st.evaluate(m, q, qd, psi, psid);
  ASSERT_LT(s0.min_obstacle_distance, 0.6);
  ASSERT_GT(psi.norm(), 0.0);
  VecQ q1 = q + 1e-4 * psi / psi.norm(), p1, d1;
  const auto s1 = st.evaluate(m, q1, qd, p1, d1);
  EXPECT_GT(s1.min_obstacle_distance, s0.min_obstacle_distance);
}

TEST(CollisionAvoidance, NoEffectBeyondAvoidanceDistance) {
  const auto m = arm();
  auto p = collision_only();
  p.collision.obstacles[0] << 5.0, 5.0;
  control::NullSpaceSubtasks st(m, p);
  VecQ q(3), qd(3), psi, psid;
  q << 0.4, 0.5, 0.3;
  qd << 0.1, 0.2, 0.3;
  (void)st.evaluate(m, q, qd, psi, psid);
  EXPECT_EQ(psi.norm(), 0.0);
  EXPECT_EQ(psid.norm(), 0.0);
}

// d psi/dt for the summed sub-tasks matches the derivative of psi along a path.
TEST(Subtasks, RateMatchesPathDerivative) {
  const auto m = arm();
  auto p = collision_only();
  p.posture.enabled = true;
  p.posture.gain = 0.5;
  p.posture.q_rest = VecQ::Constant(3, 0.1);
  p.curvature.enabled = true;
  p.curvature.gain = 0.1;
  p.curvature.limits = {{0, -1.0, 1.0}, {2, -0.9, 1.2}};
  control::NullSpaceSubtasks st(m, p);
  VecQ q(3), qd(3), psi, psid, pp, pm, tmp;
  q << 0.4, 0.5, 0.3;
  qd << 0.3, -0.2, 0.5;
  (void)st.evaluate(m, q, qd, psi, psid);
  const double h = 1e-5;
  (void)st.evaluate(m, VecQ(q + h * qd), qd, pp, tmp);
  (void)st.evaluate(m, VecQ(q - h * qd), qd, pm, tmp);
  EXPECT_LT((psid - (pp - pm) / (2 * h)).norm(), 1e-5 * (1 + psid.norm()));
}

// (A.4.2): near q_max the term pushes q back down; near q_min, up.
TEST(CurvatureLimits, PushAwayFromTheNearerLimit) {
  const auto m = arm();
  control::SubtaskParams p;
  p.curvature.enabled = true;
  p.curvature.limits = {{1, -1.0, 1.0}};
  control::NullSpaceSubtasks st(m, p);
  VecQ q(3), qd = VecQ::Zero(3), psi, psid;
  q << 0.0, 0.9, 0.0;
  (void)st.evaluate(m, q, qd, psi, psid);
  EXPECT_LT(psi[1], 0.0);
  q[1] = -0.95;
  (void)st.evaluate(m, q, qd, psi, psid);
  EXPECT_GT(psi[1], 0.0);
  EXPECT_EQ(psi[0], 0.0);
}

TEST(Subtasks, SaturationCapsNormAndKeepsDirection) {
  const auto m = arm();
  control::SubtaskParams p;
  p.posture.enabled = true;
  p.posture.gain = 10.0;
  p.posture.q_rest = VecQ::Zero(3);
  p.psi_max_norm = 0.5;
  control::NullSpaceSubtasks st(m, p);
  VecQ q(3), qd(3), psi, psid;
  q << 1.0, -2.0, 0.5;
  qd << 0.1, 0.1, 0.1;
  const auto s = st.evaluate(m, q, qd, psi, psid);
  EXPECT_TRUE(s.psi_saturated);
  EXPECT_NEAR(psi.norm(), 0.5, 1e-12);
  EXPECT_NEAR(psi.normalized().dot(-q.normalized()), 1.0, 1e-12);
}

TEST(Subtasks, ValidationNamesField) {
  const auto m = arm();
  auto p = collision_only();
  p.collision.points.push_back({7, 0.5, "bad"});
  try {
    control::NullSpaceSubtasks st(m, p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("subtasks.collision.points"), std::string::npos) << e.what();
  }
}
