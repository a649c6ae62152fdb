#include <gtest/gtest.h>

#include <cmath>

#include "teleop/monitor/bound_check.hpp"
#include "teleop/monitor/dissipation_check.hpp"
#include "teleop/monitor/precondition_check.hpp"
#include "teleop/monitor/rtsbt_params.hpp"
#include "teleop/monitor/windowed_rate.hpp"

using namespace teleop::monitor;

namespace {
RtsbtParams scenario_45() {
  RtsbtParams p;  // SEED_NOTES 5, spatial RTSBT
  p.lambda = 1.4;
  p.k_p = 1.0;
  p.k_J = 0.1;
  p.tbar_s = 0.4;
  p.tbar_r = 0.3;
  p.k_s_min = 2.5;
  p.k_r_min = 2.5;
  p.xi = 0.01 * 1 / 4.0 + 0.01 * 1 / 4.0 + 0.01 * 2 / 4.0 + 0.1 * 0.1 / 4.0;
  return p;
}
}  // namespace

TEST(RtsbtParams, LambdaMinAndRadiusOfTheSpatialScenario) {
  const RtsbtParams p = scenario_45();
  EXPECT_NEAR(q_lambda_min(p), 0.02, 1e-12);  // k_p (1 - 1.4 * 0.7)
  EXPECT_NEAR(ultimate_bound_radius(p), std::sqrt(p.xi / 0.02), 1e-12);
  RtsbtParams f = p;
  f.mu_h = 25.0 * std::sqrt(3.0);
  EXPECT_GT(ultimate_bound_radius(f), ultimate_bound_radius(p));  // forces widen the ball
  RtsbtParams bad = p;
  bad.lambda = 1.5;  // lambda Tbar = 1.05
  EXPECT_LT(q_lambda_min(bad), 0.0);
  EXPECT_TRUE(std::isinf(ultimate_bound_radius(bad)));
}

TEST(DissipationCheck, ExactlyDissipatingSignalPassesAndAnInjectionFails) {
  DissipationConfig c;
  c.window_s = 0.05;
  DissipationCheck ok(c), bad(c);
  // V = exp(-t), zQz chosen so that dV/dt = -zQz exactly.
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    const auto r = ok.push(t, std::exp(-t), std::exp(-t), 0.0);
    if (k > 60) {
      EXPECT_TRUE(r.checked);
    }
    // Same V but the claimed dissipation is 20 % larger than the actual one: violated.
    (void)bad.push(t, std::exp(-t), 1.2 * std::exp(-t), 0.0);
  }
  EXPECT_EQ(ok.counters().violations, 0u);
  EXPECT_LT(ok.counters().worst_ratio, 1.0);
  EXPECT_GT(bad.counters().violations, 100u);
  EXPECT_EQ(bad.counters().events, 1u);  // one contiguous violation
}

TEST(DissipationCheck, XiAllowsBoundedGrowth) {
  DissipationConfig c;
  DissipationCheck d(c);
  for (int k = 0; k < 500; ++k) (void)d.push(k * 1e-3, 0.01 * k * 1e-3, 0.0, 0.01);  // dV/dt = xi
  EXPECT_EQ(d.counters().violations, 0u);
  DissipationCheck e(c);
  for (int k = 0; k < 500; ++k) (void)e.push(k * 1e-3, 0.02 * k * 1e-3, 0.0, 0.01);  // twice xi
  EXPECT_GT(e.counters().violations, 0u);
}

TEST(DissipationCheck, GapsAndInvalidSamplesRestartTheWindow) {
  DissipationConfig c;
  DissipationCheck d(c);
  for (int k = 0; k < 100; ++k) (void)d.push(k * 1e-3, 1.0, 0.0, 0.0);
  // A jump in V across a 50 ms gap is not judged: the history restarts.
  const auto r = d.push(0.15, 5.0, 0.0, 0.0);
  EXPECT_FALSE(r.checked);
  EXPECT_EQ(d.counters().restarts, 1u);
  const auto q = d.push(0.151, 5.0, 0.0, 0.0, 0.0, false);
  EXPECT_FALSE(q.checked);
  EXPECT_EQ(d.counters().violations, 0u);
}

TEST(DissipationCheck, ZohPowerWidensTheTolerance) {
  DissipationConfig c;
  DissipationCheck strict(c), lenient(c);
  for (int k = 0; k < 300; ++k) {
    const double t = k * 1e-3;
    (void)strict.push(t, 0.001 * t, 0.0, 0.0, 0.0);
    (void)lenient.push(t, 0.001 * t, 0.0, 0.0, 0.002);  // reported mismatch covers the growth
  }
  EXPECT_GT(strict.counters().violations, 0u);
  EXPECT_EQ(lenient.counters().violations, 0u);
}

TEST(BoundCheck, ViolationOnlyAfterTransientAndDwell) {
  RtsbtParams p = scenario_45();
  BoundConfig c;
  c.transient_s = 1.0;
  c.dwell_s = 0.2;
  BoundCheck b(c, p);
  const double r = b.radius();
  EXPECT_NEAR(r, std::sqrt(p.xi / 0.02), 1e-12);
  for (int k = 0; k < 3000; ++k) {
    const double t = k * 1e-3;
    double z = 0.5 * r;
    if (t < 0.9) z = 10 * r;            // transient: ignored
    if (t > 1.5 && t < 1.6) z = 2 * r;  // short excursion: shorter than dwell
    if (t > 2.0 && t < 2.5) z = 2 * r;  // long excursion: violation
    (void)b.push(t, z);
  }
  EXPECT_EQ(b.events(), 1u);
  EXPECT_GT(b.violations(), 250u);
  EXPECT_NEAR(b.max_ratio(), 2.0, 1e-12);
}

TEST(BoundCheck, NonPassiveForcesUseTheWiderCorollaryBound) {
  RtsbtParams p = scenario_45();
  p.mu_h = 10.0;
  BoundConfig c;
  BoundCheck thm(c, p);
  c.with_forces = true;
  BoundCheck cor(c, p);
  EXPECT_GT(cor.radius(), thm.radius());
  const double km = (1 + 1.4 * 1.4) * 10.0;
  EXPECT_NEAR(cor.radius(), (km + std::sqrt(km * km + 4 * 0.02 * p.xi)) / (2 * 0.02), 1e-9);
}

TEST(PreconditionCheck, DelaysPerDirectionAndGainProduct) {
  RtsbtParams p = scenario_45();
  PreconditionCheck c(p);
  EXPECT_EQ(c.push_delay(Side::kLeader, 0.29, 1e-4), PremiseState::kHolds);  // T_r <= 0.3
  EXPECT_EQ(c.push_delay(Side::kLeader, 0.3001, 1e-3), PremiseState::kPossiblyViolated);
  EXPECT_EQ(c.push_delay(Side::kLeader, 0.35, 1e-3), PremiseState::kViolated);
  EXPECT_EQ(c.push_delay(Side::kFollower, 0.35, 1e-3), PremiseState::kHolds);  // T_s <= 0.4
  EXPECT_TRUE(c.gains_ok());
  p.lambda = 1.5;
  c.set_params(p);
  EXPECT_FALSE(c.gains_ok());
  EXPECT_EQ(c.counters().delay_violations, 1u);
  EXPECT_EQ(c.counters().gain_violations, 1u);
  EXPECT_NEAR(c.counters().max_lambda_tbar, 1.05, 1e-12);
}

TEST(WindowedRate, CountsOverTheLastN) {
  WindowedRate r(10);
  for (int i = 0; i < 10; ++i) r.push(i < 3);
  EXPECT_DOUBLE_EQ(r.rate(), 0.3);
  for (int i = 0; i < 3; ++i) r.push(false);
  EXPECT_DOUBLE_EQ(r.rate(), 0.0);
}

TEST(DissipationCheck, SamplesFasterThanConfiguredAreReportedNotSilentlyUnchecked) {
  DissipationConfig c;
  c.window_s = 0.05;
  c.period_s = 1e-3;
  DissipationCheck d(c);
  for (int k = 0; k < 2000; ++k) (void)d.push(k * 1e-4, 1.0, 0.0, 0.0);  // 10 kHz into a 1 kHz-sized ring
  EXPECT_EQ(d.counters().windows, 0u);
  EXPECT_GT(d.counters().short_history, 0u);
}
