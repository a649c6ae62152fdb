#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "teleop/monitor/storage_assembler.hpp"
#include "teleop/monitor/storage_terms.hpp"
#include "two_mass_sim.hpp"

using namespace teleop::monitor;
using teleop::model::MatQ;
using teleop::model::VecQ;
using teleop::model::VecX;

TEST(StorageTerms, LocalTermsFollowEquation411) {
  RtsbtParams p;
  p.lambda = 1.4;
  p.k_p = 1.0;
  p.k_J = 0.1;
  p.tbar_s = 0.4;
  p.tbar_r = 0.3;
  SideStorage side(Side::kFollower, p, 1e-3, 1.0);
  VecQ s(2);
  s << 0.3, -0.2;
  MatQ m(2, 2);
  m << 2.0, 0.5, 0.5, 1.0;
  MatQ d = MatQ::Identity(2, 2) * 2.5;
  VecX e(3), ed(3), xd(3), r(3), f(3);
  e << 0.1, 0.0, -0.1;
  ed << 0.0, 0.2, 0.0;
  xd << 1.0, 0.0, 0.0;
  r << 0.0, 0.0, 1.0;
  f << 0.0, 0.0, 2.0;
  LocalTerms t;
  // Constant Xdot for longer than the window: the integrals are known in closed form.
  for (int k = 0; k <= 1000; ++k) t = side.step(k * 1e-3, SideSignals{s, m, d, e, ed, xd, r, f, 0.0});
  EXPECT_NEAR(t.kinetic, 0.5 * s.dot(m * s), 1e-12);
  EXPECT_NEAR(t.coupling, 0.5 * 1.4 * 0.1 * 0.02, 1e-12);
  EXPECT_NEAR(t.weighted, 1.4 * 1.0 * 0.4 * 0.4 / 2.0, 1e-9);  // lambda k_p Tbar_s^2 / 2
  EXPECT_NEAR(t.plain, 0.5 * 0.1 * 0.4, 1e-9);
  EXPECT_NEAR(t.port, 2.0 * 1.0, 1e-9);  // F^T r = 2 for 1 s
  const double zqz =
      s.dot(d * s) + 1.4 * 1.4 * 0.02 + 0.5 * 0.1 * 0.04 + (1.0 - 1.4 * 0.7) * 1.0;  // k_J/2: see rtsbt_params.hpp
  EXPECT_NEAR(t.zqz, zqz, 1e-12);
  EXPECT_NEAR(t.z2, s.squaredNorm() + 0.02 + 0.04 + 1.0, 1e-12);
  const auto packed = t.pack();
  EXPECT_EQ(packed.size(), 9u);
  EXPECT_EQ(t.measurement, 0.0);  // measured exactly
  EXPECT_EQ(LocalTerms::unpack(packed).weighted, t.weighted);
}

TEST(StorageAssembler, CombinesBothSidesAndTheCrossTermAtTheSameInstant) {
  StorageAssembler a(Side::kLeader, 16);
  a.set_lambda_kp(2.0, 0.5);
  LocalTerms mine, peer;
  VecX x(2);
  for (int k = 0; k < 10; ++k) {
    mine.kinetic = k;  // varies linearly in time
    mine.port = 1.0;
    mine.z2 = 4.0;
    x << 0.1 * k, 0.0;
    a.push_local(k * 1e-3, x, mine);
  }
  peer.plain = 0.25;
  peer.port = 0.5;
  peer.z2 = 5.0;
  peer.zqz = 3.0;
  VecX xp(2);
  xp << 0.0, 0.3;
  const auto r = a.assemble(4.5e-3, xp, peer);  // between local ticks 4 and 5
  ASSERT_EQ(r.status, AssembleStatus::kOk);
  const double ebar2 = 0.45 * 0.45 + 0.3 * 0.3;
  EXPECT_NEAR(r.value.cross, 2.0 * 0.5 * ebar2, 1e-12);
  EXPECT_NEAR(r.value.v1, r.value.cross + 4.5 + 0.25, 1e-12);
  EXPECT_NEAR(r.value.v2, r.value.v1 - 1.5, 1e-12);
  EXPECT_NEAR(r.value.z_norm, 3.0, 1e-12);
  EXPECT_EQ(a.assemble(-1.0, xp, peer).status, AssembleStatus::kTooOld);
  EXPECT_EQ(a.assemble(1.0, xp, peer).status, AssembleStatus::kTooNew);
}

TEST(StorageFunction, DelayedCoupledMassesSatisfyTheDissipationCheck) {
  rig::Options o;  // lambda Tbar = 0.35 < 1, operator force for 3 s, then free
  const rig::Result r = rig::run(o);
  EXPECT_GT(r.summary.dissipation_windows, 5000u);
  // Fails with the printed Q (k_J instead of k_J/2 on edot): the rig is sensitive to it.
  EXPECT_EQ(r.summary.dissipation_windows_violated, 0u) << "worst ratio " << r.summary.dissipation_worst_ratio;
  EXPECT_EQ(r.first_degraded_t, -1.0);
  EXPECT_LT(r.v_end, 0.2 * r.v_max);  // the storage actually decays once the operator lets go
}

TEST(StorageFunction, DissipationHoldsAtTheBoundaryOfTheDelayPremise) {
  rig::Options o;
  o.lambda = 2.8;  // lambda Tbar = 0.98: Q barely positive definite, as in the 4.5 scenario
  o.tbar_s = o.T_s;
  o.tbar_r = o.T_r;
  const rig::Result r = rig::run(o);
  EXPECT_EQ(r.summary.dissipation_windows_violated, 0u) << "worst ratio " << r.summary.dissipation_worst_ratio;
}

TEST(StorageFunction, PositiveVelocityFeedbackTriggersTheDissipationCheck) {
  rig::Options o;
  o.K_sign = -1.0;  // -K s becomes +K s: energy injected, as with the printed (4.3)
  const rig::Result r = rig::run(o);
  EXPECT_GT(r.summary.dissipation_windows_violated, 0u);
  EXPECT_GT(r.summary.dissipation_violations, 0u);
  // Detected within one dissipation window (50 ms) plus the delay T_s the follower's terms need.
  EXPECT_GE(r.first_violation_t, 0.0);
  EXPECT_LT(r.first_violation_t, 0.05 + 0.2 + 0.01);
  EXPECT_EQ(r.first_cause, teleop::monitor::Cause::kDissipation);
}

TEST(StorageTerms, MeasurementAllowanceBoundsTheKineticTermsError) {
  // |1/2 (s+n)^T M (s+n) - 1/2 s^T M s| <= allowance for every |n| <= 3 sigma, and it is tight
  // to within Gershgorin's bound on lambda_max for n along M s.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + trial % 4;
    MatQ a = MatQ::Zero(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) a(i, j) = u(rng);
    const MatQ m = a * a.transpose() + 0.1 * MatQ::Identity(n, n);
    VecQ s(n), dir(n);
    for (int i = 0; i < n; ++i) {
      s[i] = u(rng);
      dir[i] = u(rng);
    }
    const double sigma = 0.01 + 0.5 * (u(rng) + 1.0);
    const double allowed = measurement_allowance(m, s, sigma);
    const VecQ noise = 3.0 * sigma * std::abs(u(rng)) * dir.normalized();
    const double err = 0.5 * (s + noise).dot(m * (s + noise)) - 0.5 * s.dot(m * s);
    ASSERT_LE(std::abs(err), allowed * (1 + 1e-12)) << trial;
  }
  MatQ m = MatQ::Identity(2, 2) * 2.0;
  VecQ s(2);
  s << 0.3, 0.4;
  EXPECT_DOUBLE_EQ(measurement_allowance(m, s, 0.1), 3.0 * 0.1 * 1.0 + 4.5 * 2.0 * 0.01);
  EXPECT_EQ(measurement_allowance(m, s, 0.0), 0.0);
}

TEST(StorageFunction, MeasurementNoiseAloneViolatesUnlessItsAllowanceIsCounted) {
  // The stable rig of DelayedCoupledMasses..., its monitors seeing velocities through noise of
  // 0.05 m/s (E|n|) held at 120 Hz, as a motion-capture estimate. The loop is the same; only
  // what the monitors see differs.
  rig::Options o;
  o.qdot_noise = 0.05;
  o.report_noise = false;
  const rig::Result blind = rig::run(o);
  EXPECT_GT(blind.summary.dissipation_windows, 5000u);
  EXPECT_GT(blind.summary.dissipation_windows_violated, 100u) << "the noise should show without its allowance";
  std::printf("blind: %llu of %llu windows violated, worst ratio %.2f\n",
              static_cast<unsigned long long>(blind.summary.dissipation_windows_violated),
              static_cast<unsigned long long>(blind.summary.dissipation_windows),
              blind.summary.dissipation_worst_ratio);
  EXPECT_EQ(blind.summary.measurement_allowance_max, 0.0);
  o.report_noise = true;
  const rig::Result told = rig::run(o);
  EXPECT_EQ(told.summary.dissipation_windows, blind.summary.dissipation_windows);
  EXPECT_EQ(told.summary.dissipation_windows_violated, 0u) << "worst ratio " << told.summary.dissipation_worst_ratio;
  EXPECT_GT(told.summary.measurement_allowance_max, 0.0);
  std::printf("told: %llu of %llu windows violated, worst ratio %.2f\n",
              static_cast<unsigned long long>(told.summary.dissipation_windows_violated),
              static_cast<unsigned long long>(told.summary.dissipation_windows), told.summary.dissipation_worst_ratio);
  // Still a detector: the destabilised loop trips it through the same noise and allowance.
  o.K_sign = -1.0;
  const rig::Result unstable = rig::run(o);
  EXPECT_GT(unstable.summary.dissipation_windows_violated, 0u);
  EXPECT_EQ(unstable.first_cause, teleop::monitor::Cause::kDissipation);
}

TEST(StorageFunction, DelayLongerThanTheMonitoredBoundTriggersTheDissipationCheck) {
  rig::Options o;
  o.lambda = 4.0;
  o.T_s = 0.35;  // actual delays far above the bounds the storage windows use
  o.T_r = 0.3;
  o.tbar_s = 0.05;
  o.tbar_r = 0.05;
  o.duration = 8.0;
  const rig::Result r = rig::run(o);
  EXPECT_GT(r.summary.dissipation_windows_violated, 0u);
  EXPECT_EQ(r.summary.late_samples, r.summary.assembled);       // every sample beyond its bound
  EXPECT_EQ(r.first_cause, teleop::monitor::Cause::kLateRate);  // the supervisor sees it first
}
