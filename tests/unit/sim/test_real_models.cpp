// The control tick and the plant step allocate nothing on the real presets either.
#include <gtest/gtest.h>

#include "teleop/control/sides.hpp"
#include "teleop/model/presets.hpp"
#include "teleop/sim/environment.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/plant.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop;
using model::VecQ;
using model::VecX;

TEST(RealModels, SpatialFollowerTickWithAllSubtasksAllocatesNothing) {
  auto m = model::make_preset("spatial2_sim");
  control::LawParams p;
  p.K = VecQ::Constant(4, 2.5);
  p.theta0 = m->params();
  p.robust.gamma = 1.0;
  p.disturbance.enabled = true;
  p.disturbance.eta = 2.0;
  p.limits.tau_max = 40;
  p.limits.rate_max_per_s = 2000;
  control::SubtaskParams s;
  s.posture.enabled = true;
  s.posture.gain = 0.5;
  s.posture.q_rest = VecQ::Constant(4, 0.3);
  s.collision.enabled = true;
  s.collision.gain = 0.05;
  VecX o(3);
  o << 0.6, -0.5, -0.8;
  s.collision.obstacles = {o};
  s.collision.points = {{1, 1.0, "tip"}, {1, 0.5, "mid"}, {1, 0.0, "base2"}};
  s.curvature.enabled = true;
  s.curvature.limits = {{0, -3.0, 3.0}, {2, -3.0, 3.0}};
  control::FollowerSide side(*m, p, s);
  VecQ q(4), qd(4);
  q << 0.5, -0.5, 0.3, 0.5;
  qd << 0.1, 0.2, -0.1, 0.05;
  control::StateMsg msg;
  msg.X = VecX::Constant(3, 0.3);
  msg.Xdot = VecX::Zero(3);
  (void)side.step(0, q, qd, msg, 1e-3);
  teleop::testing::AllocationScope scope;
  double acc = 0;
  for (int k = 1; k < 50; ++k) acc += side.step(k * 1e-3, q, qd, msg, 1e-3).tau.sum();
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(std::isfinite(acc));
}

TEST(RealModels, PlantStepsAllocateNothing) {
  for (auto integ : {sim::Integrator::kRk4, sim::Integrator::kImplicitDamping, sim::Integrator::kSemiImplicit}) {
    VecQ q(4);
    q << 0.5, -0.5, 0.3, 0.5;
    sim::Plant p(model::make_preset("spatial2_sim"), q, VecQ::Zero(4), integ);
    sim::FollowerTipForce f({}, sim::Disturbance::eq_4_24());
    const VecQ tau = VecQ::Constant(4, 0.1);
    teleop::testing::AllocationScope scope;
    for (int k = 0; k < 20; ++k) p.step(k * 5e-4, 5e-4, tau, &f);
    p.update_kinematics();
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_TRUE(p.finite());
  }
}

// The exact collision-avoidance rate (body_point_rate of the spatial PCC) matches the path
// derivative of psi, also inside the safe-distance floor.
TEST(RealModels, CollisionPsiRateMatchesPathDerivativeOnSpatialPcc) {
  auto m = model::make_preset("spatial2_sim");
  control::SubtaskParams s;
  s.collision.enabled = true;
  s.collision.gain = 0.05;
  s.collision.r = 0.2;
  s.collision.R = 0.6;
  s.collision.points = {{1, 1.0, "tip"}, {1, 0.5, "mid"}, {1, 0.0, "base2"}};
  VecQ q(4), qd(4);
  q << 0.5, -0.5, 0.3, 0.5;
  qd << 0.3, -0.2, 0.4, 0.1;
  control::NullSpaceSubtasks probe(*m, s);
  VecQ pr, prd;
  (void)probe.evaluate(*m, q, qd, pr, prd);
  model::VecX tip;
  model::MatXQ jp;
  m->body_point(q, 1, 1.0, tip, jp);
  for (double dist : {0.4, 0.205}) {  // between r and R, then inside the floor
    auto p = s;
    const model::VecX o = tip + dist * model::VecX::Unit(3, 0);
    p.collision.obstacles = {o};
    control::NullSpaceSubtasks st(*m, p);
    VecQ psi, psid, pp, pm, tmp;
    (void)st.evaluate(*m, q, qd, psi, psid);
    ASSERT_GT(psi.norm(), 0.0);
    const double h = 1e-6;
    (void)st.evaluate(*m, VecQ(q + h * qd), qd, pp, tmp);
    (void)st.evaluate(*m, VecQ(q - h * qd), qd, pm, tmp);
    const VecQ fd = (pp - pm) / (2 * h);
    EXPECT_LT((psid - fd).norm(), 1e-4 * (1 + fd.norm()))
        << "dist " << dist << " psid " << psid.transpose() << " fd " << fd.transpose();
  }
}

// A scenario names the spatial robot in either chart: spatial2_sim_cv, or spatial2_sim with
// options.chart = 1; other chart values stop with the field named.
TEST(RealModels, SpatialPresetsTakeTheChartOption) {
  sim::ModelSpec spec;
  spec.preset = "spatial2_sim_cv";
  spec.options = {{"quadrature_order", 12}, {"alpha_base", 3.0}};
  auto cv = sim::make_model(spec, "follower.model");
  ASSERT_EQ(dynamic_cast<const model::SpatialPcc&>(*cv).chart(), model::PccChart::kBendVector);
  EXPECT_EQ(dynamic_cast<const model::SpatialPcc&>(*cv).parameters().quadrature_order, 12);
  spec.preset = "spatial2_sim";
  spec.options = {{"chart", 1}};
  EXPECT_EQ(dynamic_cast<const model::SpatialPcc&>(*sim::make_model(spec, "m")).chart(), model::PccChart::kBendVector);
  spec.options = {{"chart", 0}};
  EXPECT_EQ(dynamic_cast<const model::SpatialPcc&>(*sim::make_model(spec, "m")).chart(), model::PccChart::kBendAngle);
  spec.options = {{"chart", 2}};
  try {
    (void)sim::make_model(spec, "follower.model");
    FAIL() << "chart 2 accepted";
  } catch (const sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("follower.model.options.chart: must be 0"), std::string::npos) << e.what();
  }
}
