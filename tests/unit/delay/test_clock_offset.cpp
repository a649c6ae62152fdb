#include <gtest/gtest.h>

#include <cmath>

#include "teleop/delay/clock_offset.hpp"
#include "teleop/delay/rng.hpp"

using namespace teleop::delay;

namespace {
// One ping-pong: the remote clock reads local - true_offset. Delays in seconds.
void exchange(ClockOffsetEstimator& est, std::int64_t t1_local, std::int64_t true_offset, double fwd_s, double turn_s,
              double back_s) {
  const auto ns = [](double s) { return static_cast<std::int64_t>(s * 1e9); };
  const std::int64_t t2 = t1_local + ns(fwd_s) - true_offset;
  const std::int64_t t3 = t2 + ns(turn_s);
  const std::int64_t t4 = t3 + true_offset + ns(back_s);
  (void)est.add(t1_local, t2, t3, t4);
}
}  // namespace

TEST(ClockOffset, ConvergesWithinStatedUncertaintyUnderAsymmetricRandomDelays) {
  ClockOffsetEstimator est;
  Rng rng(5);
  const std::int64_t true_offset = 1'700'000'000'000'000'000LL;  // epoch-sized offset
  for (int i = 0; i < 200; ++i) {
    // Forward path slower and noisier than the return path, exponential-ish tails.
    const double fwd = 150e-6 + 400e-6 * -std::log(rng.uniform());
    const double back = 80e-6 + 100e-6 * -std::log(rng.uniform());
    const std::int64_t t1 = 1'000'000'000LL + i * 100'000'000LL;
    exchange(est, t1, true_offset, fwd, 20e-6, back);
    if (i < 3) {
      EXPECT_FALSE(est.estimate(t1 + 2'000'000));
      continue;
    }
    const auto e = est.estimate(t1 + 2'000'000);
    ASSERT_TRUE(e);
    const double err_s = static_cast<double>(e->offset_ns - true_offset) * 1e-9;
    ASSERT_LE(std::abs(err_s), e->uncertainty_s) << i;
    if (i > 50) {
      EXPECT_LT(e->uncertainty_s, 400e-6);  // floor: half the 250 us minimum round trip
    }
  }
}

TEST(ClockOffset, SpikesDoNotMoveTheEstimate) {
  ClockOffsetEstimator est;
  const std::int64_t true_offset = -42'000'000;
  for (int i = 0; i < 20; ++i) exchange(est, i * 10'000'000LL, true_offset, 100e-6, 0, 100e-6);
  const auto before = est.estimate(200'000'000);
  ASSERT_TRUE(before);
  // Grossly asymmetric spikes (50 ms one way): their round trips are long, so not chosen.
  for (int i = 20; i < 40; ++i) exchange(est, i * 10'000'000LL, true_offset, 50e-3, 0, 100e-6);
  const auto after = est.estimate(400'000'000);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->offset_ns, before->offset_ns);
  EXPECT_NEAR(static_cast<double>(after->offset_ns - true_offset), 0.0, 1.0);
}

TEST(ClockOffset, ConstantAsymmetryIsTheResidualAndWithinUncertainty) {
  ClockOffsetEstimator est;
  // 300 ms one way, 400 ms back (the dissertation's T_r, T_s if sync went through the emulator).
  for (int i = 0; i < 10; ++i) exchange(est, i * 1'000'000'000LL, 0, 0.3, 0.0, 0.4);
  const auto e = est.estimate(10'000'000'000LL);
  ASSERT_TRUE(e);
  EXPECT_NEAR(static_cast<double>(e->offset_ns) * 1e-9, 0.05, 1e-6);  // (back - fwd) / 2
  EXPECT_LE(0.05, e->uncertainty_s);
}

TEST(ClockOffset, RejectsImpossibleAndSlowExchanges) {
  ClockOffsetConfig cfg;
  cfg.max_round_trip_s = 0.01;
  ClockOffsetEstimator est(cfg);
  EXPECT_EQ(est.add(1000, 500, 2000, 1100), OffsetSampleStatus::kRejectedNegativeRtt);
  EXPECT_EQ(est.add(0, 0, 0, 20'000'000), OffsetSampleStatus::kRejectedSlow);
  EXPECT_EQ(est.add(0, 0, 0, 1'000'000), OffsetSampleStatus::kAccepted);
}

TEST(ClockOffset, UncertaintyGrowsWithAgeByTheDriftBound) {
  ClockOffsetConfig cfg;
  cfg.min_samples = 1;
  cfg.drift_ppm = 100;
  ClockOffsetEstimator est(cfg);
  exchange(est, 0, 0, 50e-6, 0, 50e-6);
  const auto e0 = est.estimate(100'000);
  const auto e1 = est.estimate(10'000'100'000LL);
  ASSERT_TRUE(e0 && e1);
  EXPECT_NEAR(e1->uncertainty_s - e0->uncertainty_s, 100e-6 * 10.0, 1e-7);
}

TEST(ClockOffset, StaleExchangesLeaveTheWindow) {
  ClockOffsetConfig cfg;
  cfg.min_samples = 1;
  cfg.max_age_s = 5.0;
  ClockOffsetEstimator est(cfg);
  exchange(est, 0, 1000, 50e-6, 0, 50e-6);
  EXPECT_TRUE(est.estimate(4'000'000'000LL));
  EXPECT_FALSE(est.estimate(6'000'000'000LL));  // older than max_age: no estimate rather than a stale one
}
