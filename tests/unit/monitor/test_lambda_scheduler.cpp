#include <gtest/gtest.h>

#include <cmath>

#include "teleop/monitor/lambda_scheduler.hpp"

using namespace teleop::monitor;

TEST(LambdaScheduler, ReducesLambdaWhenDelayGrowsAndRestoresIt) {
  LambdaSchedulerConfig c;
  c.lambda_nominal = 1.4;
  c.margin = 0.05;
  LambdaScheduler s(c);
  const double dt = 1e-3;
  double tbar = 0.6;  // 1.4 * 0.6 = 0.84: fine
  for (int k = 0; k < 1000; ++k) s.step(dt, tbar);
  EXPECT_DOUBLE_EQ(s.state().lambda, 1.4);
  tbar = 0.9;  // needs lambda <= 0.95 / 0.9; lowered, it goes to (0.95 - hysteresis) / 0.9
  double t_ok = -1;
  for (int k = 0; k < 5000; ++k) {
    const auto& st = s.step(dt, tbar);
    if (t_ok < 0 && st.lambda * tbar <= 1 - c.margin + 1e-12) t_ok = k * dt;
  }
  EXPECT_NEAR(s.state().lambda, (0.95 - c.hysteresis) / 0.9, 1e-12);
  EXPECT_TRUE(s.state().settled);
  EXPECT_GT(t_ok, 0.0);
  EXPECT_LT(t_ok, 1.0);  // reached with rate_down 2/s and accel 10/s^2 well within 1 s
  tbar = 0.6;
  for (int k = 0; k < 10000; ++k) s.step(dt, tbar);
  EXPECT_DOUBLE_EQ(s.state().lambda, 1.4);
}

TEST(LambdaScheduler, RateAndAccelerationBoundedSoNoTorqueSteps) {
  LambdaSchedulerConfig c;
  c.lambda_nominal = 1.4;
  c.rate_down = 2.0;
  c.rate_up = 0.2;
  c.accel = 10.0;
  LambdaScheduler s(c);
  const double dt = 1e-3;
  double prev = s.state().lambda, prev_rate = 0.0;
  for (int k = 0; k < 8000; ++k) {
    const double tbar = (k / 2000) % 2 ? 1.5 : 0.5;  // delay steps up and down
    const auto& st = s.step(dt, tbar);
    const double rate = (st.lambda - prev) / dt;
    EXPECT_LE(std::abs(rate), 2.0 + 1e-9);
    // lambda_dot continuous: changes by at most accel dt per tick (1.5x at the final snap to target)
    EXPECT_LE(std::abs(rate - prev_rate), 1.5 * 10.0 * dt) << k;
    prev = st.lambda;
    prev_rate = rate;
  }
}

TEST(LambdaScheduler, SupervisorFactorDegradesLambda) {
  LambdaSchedulerConfig c;
  c.lambda_nominal = 1.0;
  LambdaScheduler s(c);
  for (int k = 0; k < 5000; ++k) s.step(1e-3, 0.2, 0.5);
  EXPECT_NEAR(s.state().lambda, 0.5, 1e-12);
  EXPECT_NEAR(s.state().tbar_allowed, 0.95 / 0.5, 1e-12);
}

TEST(LambdaScheduler, SuddenDelayJumpIsReportedUntilLambdaCatchesUp) {
  LambdaSchedulerConfig c;
  c.lambda_nominal = 1.4;
  LambdaScheduler s(c);
  for (int k = 0; k < 100; ++k) s.step(1e-3, 0.7);
  EXPECT_TRUE(s.state().premise_ok);
  const auto& st = s.step(1e-3, 1.0);  // lambda Tbar = 1.4: premise broken until lambda drops
  EXPECT_FALSE(st.premise_ok);
  EXPECT_FALSE(st.settled);
  EXPECT_LT(st.tbar_allowed, 1.0);  // do not raise the playout delay to 1.0 yet
  int k = 0;
  while (!s.state().premise_ok && k < 5000) {
    s.step(1e-3, 1.0);
    ++k;
  }
  EXPECT_LT(k, 1000);
  EXPECT_GT(k, 10);  // bounded rate: not instantaneous
}

// Delays that wander inside the hysteresis band (a real link's do, by fractions of a
// millisecond) leave lambda where it is, so the dissipation checks (valid only at constant
// lambda) keep running; a delay beyond the band still moves it.
TEST(LambdaScheduler, SmallDelayWanderLeavesLambdaSettled) {
  LambdaSchedulerConfig c;
  c.lambda_nominal = 1.4;
  c.hysteresis = 0.02;
  LambdaScheduler s(c);
  const double dt = 1e-3;
  for (int k = 0; k < 3000; ++k) s.step(dt, 0.7005);  // lambda Tbar = 0.98 > 0.95: lowered once
  const double settled = s.state().lambda;
  EXPECT_NEAR(settled, (0.95 - c.hysteresis) / 0.7005, 1e-12);
  int unsettled = 0;
  for (int k = 0; k < 20000; ++k) {
    const double tbar = 0.7005 + 0.002 * std::sin(0.37 * k) + 0.0005 * std::sin(0.011 * k);
    if (!s.step(dt, tbar).settled) ++unsettled;
  }
  EXPECT_EQ(unsettled, 0);
  EXPECT_DOUBLE_EQ(s.state().lambda, settled);
  for (int k = 0; k < 3000; ++k) s.step(dt, 0.75);  // beyond (0.95) / lambda: lowered again
  EXPECT_NEAR(s.state().lambda, (0.95 - c.hysteresis) / 0.75, 1e-12);
  EXPECT_TRUE(s.state().settled);
}

// Without the band, the same wander keeps lambda moving: what the band is for.
TEST(LambdaScheduler, WithoutHysteresisSmallDelayWanderMovesLambda) {
  LambdaSchedulerConfig c;
  c.lambda_nominal = 1.4;
  c.hysteresis = 0.0;
  LambdaScheduler s(c);
  for (int k = 0; k < 3000; ++k) s.step(1e-3, 0.7005);
  int unsettled = 0;
  for (int k = 0; k < 20000; ++k) {
    const double tbar = 0.7005 + 0.002 * std::sin(0.37 * k) + 0.0005 * std::sin(0.011 * k);
    if (!s.step(1e-3, tbar).settled) ++unsettled;
  }
  EXPECT_GT(unsettled, 10000);
}
