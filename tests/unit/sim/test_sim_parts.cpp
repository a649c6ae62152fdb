#include <gtest/gtest.h>

#include <cmath>

#include "planar_arm.hpp"
#include "teleop/sim/actuator.hpp"
#include "teleop/sim/delay_line.hpp"
#include "teleop/sim/environment.hpp"
#include "teleop/sim/operator.hpp"
#include "teleop/sim/plant.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop;
using model::VecQ;
using model::VecX;

namespace {
control::StateMsg msg(double t, double x) {
  control::StateMsg m;
  m.stamp_s = t;
  m.X = VecX::Constant(2, x);
  m.Xdot = VecX::Zero(2);
  return m;
}
}  // namespace

TEST(DelayLine, DeliversExactlyAfterConstantDelayAndHoldsInitialBefore) {
  sim::DelayLine line(std::make_unique<sim::ConstantDelay>(0.3), 1e-3, msg(0, -1.0));
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 1e-3;
    line.send(msg(t, t));
    const auto& r = line.receive(t);
    if (t < 0.3 - 1e-12) {
      EXPECT_EQ(r.X[0], -1.0);  // the initial state is held until the first message arrives
    } else {
      EXPECT_NEAR(r.X[0], t - 0.3, 1e-9) << "t=" << t;
    }
  }
}

TEST(DelayLine, ZeroDelayDeliversSameTick) {
  sim::DelayLine line(std::make_unique<sim::ConstantDelay>(0.0), 1e-3, msg(0, -1.0));
  line.send(msg(0.005, 7.0));
  EXPECT_EQ(line.receive(0.005).X[0], 7.0);
}

TEST(DelayLine, SendReceiveAllocateNothing) {
  sim::DelayLine line(std::make_unique<sim::ConstantDelay>(0.4), 1e-3, msg(0, 0));
  const auto m = msg(0, 1);
  teleop::testing::AllocationScope scope;
  for (int k = 0; k < 2000; ++k) {
    auto mm = m;
    mm.stamp_s = k * 1e-3;
    line.send(mm);
    (void)line.receive(k * 1e-3);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(Actuator, FirstOrderLagReachesSixtyThreePercentAtTimeConstant) {
  sim::ActuatorParams p;
  p.enabled = true;
  p.time_constant_s = 0.05;
  sim::Actuator a(p, 1, 1e-3);
  a.command(VecQ::Constant(1, 1.0));
  double y = 0;
  for (int i = 0; i < 250; ++i) y = a.advance(2e-4)[0];  // 50 ms
  EXPECT_NEAR(y, 1.0 - std::exp(-1.0), 1e-9);
}

TEST(Actuator, DeadTimeDelaysByWholeTicksAndRateLimitCaps) {
  sim::ActuatorParams p;
  p.enabled = true;
  p.dead_time_s = 0.003;
  p.rate_limit_per_s = 100.0;
  sim::Actuator a(p, 1, 1e-3);
  std::vector<double> out;
  for (int k = 0; k < 6; ++k) {
    a.command(VecQ::Constant(1, 1.0));
    out.push_back(a.advance(1e-3)[0]);
  }
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[2], 0.0);
  EXPECT_NEAR(out[3], 0.1, 1e-12);  // 100 Nm/s * 1 ms
  EXPECT_NEAR(out[5], 0.3, 1e-12);
}

TEST(Operator, SpringDamperSaturatedPerAxisAndZeroWhenFree) {
  sim::OperatorParams p;
  p.stiffness = 350;
  p.damping = 80;
  p.force_max = 25;
  VecX target(3);
  target << 1, -1, -0.5;
  p.schedule.push_back({5, 15, target});
  sim::Operator op(p);
  VecX X(3), V(3);
  X << 0.99, -0.5, -0.5;
  V << 0.0, 0.0, 0.1;
  const VecX f = op.force(6.0, X, V);
  EXPECT_NEAR(f[0], 3.5, 1e-9);
  EXPECT_EQ(f[1], -25.0);
  EXPECT_NEAR(f[2], -8.0, 1e-9);
  EXPECT_EQ(op.force(4.9, X, V).norm(), 0.0);
  EXPECT_EQ(op.force(15.0, X, V).norm(), 0.0);
  const auto full = sim::full_schedule(p.schedule, 20);
  ASSERT_EQ(full.size(), 3u);
  EXPECT_FALSE(full[0].target.has_value());
  EXPECT_TRUE(full[1].target.has_value());
  EXPECT_DOUBLE_EQ(full[2].start_s, 15.0);
}

TEST(Wall, PushesOnlyWhilePenetratingAndReportsForce) {
  sim::Wall w;
  w.normal = VecX(3);
  w.normal << 0, 1, 0;
  w.offset = 0.5;
  VecX X(3), V = VecX::Zero(3);
  X << 0, 0.49, 0;
  EXPECT_EQ(sim::wall_contact({w}, X, V).F_e.norm(), 0.0);
  X[1] = 0.51;
  const auto c = sim::wall_contact({w}, X, V);
  EXPECT_NEAR(c.penetration_m, 0.01, 1e-12);
  EXPECT_NEAR(c.F_e[1], 10.5, 1e-9);  // 1050 N/m * 1 cm, robot pushes the wall along +y
  V[1] = -5.0;                        // leaving fast: the damper may not pull
  EXPECT_EQ(sim::wall_contact({w}, X, V).F_e.norm(), 0.0);
}

// SEED_NOTES 5: the printed 1.9264 is the norm of per-axis amplitude sums; max ||w(t)|| ~ 1.174.
TEST(Disturbance, Eq424MaximumNormIsAbout1p174) {
  const auto d = sim::Disturbance::eq_4_24();
  double mx = 0;
  for (int k = 0; k < 200000; ++k) mx = std::max(mx, d.at(k * 1e-3, 3).norm());
  EXPECT_NEAR(mx, 1.174, 0.01);
}

// Undamped, unforced, no gravity: RK4 at 1 kHz conserves energy to high accuracy.
TEST(Plant, Rk4ConservesEnergyOfFreeArm) {
  auto arm = std::make_unique<teleop::testing::PlanarArm>(std::vector<double>{1.0, 0.8}, std::vector<double>{1.0, 0.5},
                                                          0.7, 0.0);
  const auto* raw = arm.get();
  VecQ q0(2), v0(2);
  q0 << 0.3, 0.8;
  v0 << 1.0, -0.5;
  sim::Plant p(std::move(arm), q0, v0, sim::Integrator::kRk4);
  model::Data d = raw->make_data();
  auto energy = [&] {
    raw->compute_dynamics(d, p.q(), p.qdot());
    return 0.5 * p.qdot().dot(d.M * p.qdot()) + 0.5 * 0.7 * p.q().squaredNorm();
  };
  const double e0 = energy();
  const VecQ tau = VecQ::Zero(2);
  for (int k = 0; k < 5000; ++k) p.step(k * 1e-3, 1e-3, tau, nullptr);
  EXPECT_NEAR(energy(), e0, 1e-6 * e0);
}

TEST(Plant, StepAllocatesNothing) {
  auto arm = std::make_unique<teleop::testing::PlanarArm>(std::vector<double>{1.0, 0.8, 0.5},
                                                          std::vector<double>{1.0, 0.5, 0.3}, 0.7, 0.2, 9.81);
  sim::Plant p(std::move(arm), VecQ::Constant(3, 0.2), VecQ::Zero(3), sim::Integrator::kRk4);
  sim::FollowerTipForce f({}, sim::Disturbance::eq_4_24());
  const VecQ tau = VecQ::Constant(3, 0.1);
  teleop::testing::AllocationScope scope;
  for (int k = 0; k < 100; ++k) p.step(k * 1e-3, 1e-3, tau, &f);
  EXPECT_EQ(scope.count(), 0u);
}
