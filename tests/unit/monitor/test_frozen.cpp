// The frozen-measurement check and what the supervisor does with it: a q that repeats bit for
// bit while the reference moves the error is a frozen stream (fault, actuators off); a resting
// arm, a MoCap estimate held between frames, and a moving arm are not.
#include <gtest/gtest.h>

#include <cmath>

#include "teleop/monitor/frozen_check.hpp"
#include "teleop/monitor/supervisor.hpp"

namespace {

using teleop::model::VecQ;
using teleop::model::VecX;
using namespace teleop::monitor;

constexpr double kDt = 1e-3;

VecQ q_of(double a) {
  VecQ q(3);
  q << a, 0.5 * a, -0.25;
  return q;
}
VecX e_of(double x) {
  VecX e(3);
  e << x, 0.0, 0.0;
  return e;
}

TEST(FrozenMeasurement, FlagsAStreamThatStopsWhileTheReferenceMoves) {
  FrozenMeasurementCheck c(FrozenConfig{});
  int first = -1;
  for (int k = 0; k < 400; ++k) {
    const double t = k * kDt;
    const VecQ q = q_of(t < 0.1 ? t : 0.1);  // the sensor freezes at 0.1 s ...
    const VecX e = e_of(0.1 * t);            // ... while the reference moves on at 0.1 m/s
    if (c.push(q, e, kDt) && first < 0) first = k;
  }
  // Frozen from 0.1 s; the 0.1 s dwell and the 5 mm (50 ms at 0.1 m/s) are both met at 0.2 s.
  EXPECT_NEAR(first, 200, 2);
  EXPECT_EQ(c.counters().episodes, 1u);
  EXPECT_EQ(c.counters().ticks, 400u);
  EXPECT_NEAR(c.counters().longest_frozen_s, 0.3, 2e-3);
  EXPECT_FALSE(c.push(q_of(0.2), e_of(0.05), kDt)) << "a measurement that moves again clears it";
}

// A node's gate switching to hold moves e by the sync error at once; with the estimate already
// frozen (a MoCap dropout the port has noticed) that jump is not a moving reference. After the
// switch the check measures from the new e: a hold's fixed reference never flags, a resync ramp does.
TEST(FrozenMeasurement, AReferenceSwitchReAnchorsTheErrorSoAHoldsJumpIsNotAMovingReference) {
  FrozenMeasurementCheck told(FrozenConfig{});
  bool told_flagged_in_hold = false;
  int told_first_in_ramp = -1;
  for (int k = 0; k < 600; ++k) {
    const double t = k * kDt;
    const VecQ q = q_of(0.05);  // frozen from the start
    const VecX e = t < 0.095 ? e_of(0.001)
                   : t < 0.3 ? e_of(0.0)
                             : e_of(0.1 * (t - 0.3));  // hold at 95 ms, ramp at 0.3 s
    if (k == 95 || k == 300) told.reference_switched();
    const bool f = told.push(q, e, kDt);
    if (t < 0.3) told_flagged_in_hold = told_flagged_in_hold || f;
    if (t >= 0.3 && f && told_first_in_ramp < 0) told_first_in_ramp = k;
  }
  EXPECT_FALSE(told_flagged_in_hold);
  // The ramp moves e 5 mm in 50 ms; the dwell restarts at the switch (0.1 s): flagged at 0.4 s.
  EXPECT_NEAR(told_first_in_ramp, 400, 2);
  FrozenMeasurementCheck big(FrozenConfig{});
  FrozenMeasurementCheck big_told(FrozenConfig{});
  bool big_flagged = false, big_told_flagged = false;
  for (int k = 0; k < 300; ++k) {
    const VecX e = k < 95 ? e_of(0.012) : e_of(0.0);  // a 12 mm sync error held at 95 ms
    if (k == 95) big_told.reference_switched();
    big_flagged = big.push(q_of(0.05), e, kDt) || big_flagged;
    big_told_flagged = big_told.push(q_of(0.05), e, kDt) || big_told_flagged;
  }
  EXPECT_TRUE(big_flagged) << "without the switch, the hold's 12 mm jump reads as a moving reference";
  EXPECT_FALSE(big_told_flagged);
}

TEST(FrozenMeasurement, RestingArmsMoCapFramesAndMovingArmsAreNotFrozen) {
  FrozenMeasurementCheck rest(FrozenConfig{});
  FrozenMeasurementCheck mocap(FrozenConfig{});
  FrozenMeasurementCheck moving(FrozenConfig{});
  for (int k = 0; k < 5000; ++k) {
    const double t = k * kDt;
    EXPECT_FALSE(rest.push(q_of(0.3), e_of(0.01), kDt)) << "at rest, reference at rest: nothing to see";
    // A 100 Hz MoCap estimate: each frame held for 10 ticks while the arm and the reference move.
    EXPECT_FALSE(mocap.push(q_of(0.01 * std::floor(t * 100.0)), e_of(0.2 * t), kDt)) << "t " << t;
    EXPECT_FALSE(moving.push(q_of(std::sin(t)), e_of(0.2 * t), kDt));
  }
  EXPECT_EQ(rest.counters().episodes + mocap.counters().episodes + moving.counters().episodes, 0u);
  EXPECT_NEAR(mocap.counters().longest_frozen_s, 9e-3, 1.5e-3);
  EXPECT_EQ(rest.counters().ticks, 5000u) << "every tick was checked";
}

TEST(FrozenMeasurement, DisabledChecksNothing) {
  FrozenConfig cfg;
  cfg.enabled = false;
  FrozenMeasurementCheck c(cfg);
  for (int k = 0; k < 500; ++k) EXPECT_FALSE(c.push(q_of(0.1), e_of(0.001 * k), kDt));
  EXPECT_EQ(c.counters().ticks, 0u);
}

TEST(FrozenMeasurement, SupervisorLatchesAFaultWithTheActuatorsOff) {
  SupervisorConfig cfg;
  Supervisor s(cfg);
  SupervisorInputs in;
  in.peer_alive = in.peer_synced = true;
  double t = 0;
  for (; t < 3.0; t += kDt) (void)s.step(t, kDt, in);
  ASSERT_EQ(s.mode(), Mode::kRun);
  EXPECT_FALSE(s.outputs().actuators_off);
  in.sensor_frozen = true;
  const auto& o = s.step(t, kDt, in);
  EXPECT_EQ(o.mode, Mode::kFault);
  EXPECT_TRUE(o.actuators_off);
  EXPECT_EQ(s.log(s.log_size() - 1).cause, Cause::kSensorFrozen);
  EXPECT_EQ(to_string(Cause::kSensorFrozen), "sensor_frozen");
  in.sensor_frozen = false;
  for (double u = 0; u < 5.0; u += kDt) (void)s.step(t + u, kDt, in);
  EXPECT_EQ(s.mode(), Mode::kFault) << "latched: the sensor coming back does not re-couple by itself";
  s.reset(t + 5.0);
  EXPECT_EQ(s.mode(), Mode::kSync);
  EXPECT_FALSE(s.step(t + 5.0, kDt, in).actuators_off);
}

}  // namespace

#include <Eigen/Eigenvalues>

#include "teleop/monitor/sampled_gain_check.hpp"

namespace {

using teleop::model::MatQ;

// The eval suite's explicit gains on the smallest inertia of the spatial chart at straight.
TEST(SampledGain, ExplicitFeedbackPastDtKOverMOfTwoIsFlagged) {
  MatQ M = MatQ::Zero(2, 2);
  M << 0.0114, 0.0, 0.0, 0.5;
  VecQ k25 = VecQ::Constant(2, 25.0), k21 = VecQ::Constant(2, 21.0);
  SampledGainCheck unstable(k25, kDt), stable(k21, kDt);
  EXPECT_TRUE(unstable.push(M));
  EXPECT_NEAR(unstable.counters().max_ratio, 25e-3 / 0.0114, 1e-9);
  EXPECT_FALSE(stable.push(M));
  EXPECT_NEAR(stable.counters().max_ratio, 21e-3 / 0.0114, 1e-9);
  EXPECT_EQ(unstable.counters().unstable, 1u);
  EXPECT_EQ(stable.counters().ticks, 1u);
}

TEST(SampledGain, CoupledInertiaUsesTheEigenvaluesOfMInverseK) {
  MatQ M = MatQ::Zero(3, 3);
  M << 0.30, 0.05, 0.01, 0.05, 0.08, 0.02, 0.01, 0.02, 0.015;
  VecQ k(3);
  k << 10.0, 4.0, 2.0;
  SampledGainCheck c(k, kDt);
  (void)c.push(M);
  const Eigen::MatrixXd A = Eigen::MatrixXd(M).inverse() * Eigen::MatrixXd(k.asDiagonal());
  const double want = kDt * Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().real().maxCoeff();
  EXPECT_NEAR(c.counters().max_ratio, want, 1e-12);
}

TEST(SampledGain, ImplicitLawHasNoSuchPremise) {
  SampledGainCheck c(VecQ(), kDt);
  EXPECT_FALSE(c.enabled());
  EXPECT_FALSE(c.push(MatQ::Identity(2, 2) * 1e-6));
  EXPECT_EQ(c.counters().ticks, 0u) << "nothing checked is reported as nothing checked";
}

TEST(SampledGain, SupervisorGoesToFaultWithTheActuatorsOff) {
  Supervisor s(SupervisorConfig{});
  SupervisorInputs in;
  in.peer_alive = in.peer_synced = true;
  in.sampled_unstable = true;
  const auto& o = s.step(0.0, kDt, in);
  EXPECT_EQ(o.mode, Mode::kFault) << "from the first tick, before any coupling";
  EXPECT_TRUE(o.actuators_off);
  EXPECT_EQ(to_string(s.log(0).cause), "sampled_unstable");
}

}  // namespace
