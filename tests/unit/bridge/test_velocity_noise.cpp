// The alpha-beta tracker's velocity noise, estimated from its residuals (velocity_noise.hpp),
// against the tracker's own errors on trajectories with white measurement noise.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/velocity_noise.hpp"
#include "teleop/emulators/rig_geometry.hpp"

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
namespace bn = teleop::bridge::natnet;
using teleop::model::VecQ;

namespace {

using Mat2 = std::array<std::array<double, 2>, 2>;

// P = A P A^T + b b^T by iteration, and var(dr) / sigma^2 from the same model: an independent
// check of the closed forms in velocity_noise.hpp.
double gain_by_iteration(double a, double b) {
  const Mat2 A{{{1 - a, 1 - a}, {-b, 1 - b}}};
  const std::array<double, 2> bb{a, b};
  Mat2 P{};
  for (int it = 0; it < 20000; ++it) {
    Mat2 n{};
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        double s = bb[i] * bb[j];
        for (int k = 0; k < 2; ++k)
          for (int l = 0; l < 2; ++l) s += A[i][k] * P[k][l] * A[j][l];
        n[i][j] = s;
      }
    P = n;
  }
  const std::array<double, 2> g{A[0][0] - 1 + A[1][0], A[0][1] + A[1][1] - 1};  // [1 1] (A - I)
  double gpg = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) gpg += g[i] * P[i][j] * g[j];
  return P[1][1] / (1 + (1 + a + b) * (1 + a + b) + gpg);
}

struct TrackerRun {
  double estimated = 0;  // VelocityNoise::std_dev at the end
  double actual = 0;     // rms of the tracker's velocity error over the second half
};

// One coordinate tracked at 120 Hz: truth q(t) = v t + amp sin(2 pi f t), measurement + N(0, sigma).
TrackerRun run_tracker(double alpha, double beta, double sigma, double v, double amp, double f, int frames) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, sigma);
  const double dt = 1.0 / 120.0;
  tb::VelocityNoise vn(alpha, beta, 1e6);  // a plain mean: the formula, not the 1 s window's spread
  VecQ r(1);
  double q = 0, qd = v + amp * 2 * M_PI * f, sum_sq = 0;
  int n = 0;
  for (int k = 1; k < frames; ++k) {
    const double t = k * dt;
    const double truth = v * t + amp * std::sin(2 * M_PI * f * t);
    const double truth_v = v + amp * 2 * M_PI * f * std::cos(2 * M_PI * f * t);
    const double pred = q + dt * qd;
    r[0] = truth + noise(rng) - pred;
    q = pred + alpha * r[0];
    qd += beta / dt * r[0];
    vn.update(r, dt);
    if (k > frames / 2) {
      sum_sq += (qd - truth_v) * (qd - truth_v);
      ++n;
    }
  }
  return {vn.std_dev(), std::sqrt(sum_sq / n)};
}

}  // namespace

TEST(VelocityNoise, ClosedFormGainMatchesTheTrackersCovarianceRecursion) {
  for (const auto& [a, b] : {std::pair{0.5, 0.1}, {0.3, 0.05}, {0.8, 0.4}, {1.0, 1.0}, {0.2, 0.01}}) {
    const double want = gain_by_iteration(a, b);
    EXPECT_NEAR(tb::alpha_beta_velocity_gain(a, b), want, 1e-9 * want) << a << " " << b;
  }
}

TEST(VelocityNoise, MatchesTheVelocityErrorOfATrackerAtConstantVelocity) {
  // Constant velocity: the tracker has no lag, its velocity error is all noise.
  for (const double sigma : {0.001, 0.01}) {
    const TrackerRun r = run_tracker(0.5, 0.1, sigma, 0.4, 0.0, 0.0, 60000);
    EXPECT_NEAR(r.estimated, r.actual, 0.05 * r.actual) << sigma;
    EXPECT_GT(r.actual, 0.0);
  }
}

TEST(VelocityNoise, AMovingArmDoesNotInflateTheEstimate) {
  // 0.5 rad at 0.5 Hz: the residual carries the tracker's lag (a smooth bias), its first
  // difference does not. The lag itself makes the velocity error larger than the noise.
  const TrackerRun still = run_tracker(0.5, 0.1, 0.005, 0.0, 0.0, 0.0, 60000);
  const TrackerRun moving = run_tracker(0.5, 0.1, 0.005, 0.0, 0.5, 0.5, 60000);
  EXPECT_NEAR(moving.estimated, still.estimated, 0.05 * still.estimated);
  EXPECT_GT(moving.actual, 1.5 * still.actual) << "the lag the estimate leaves out";
}

TEST(VelocityNoise, ZeroWithoutNoiseAndBeforeTwoResiduals) {
  tb::VelocityNoise vn(0.5, 0.1, 1.0);
  EXPECT_EQ(vn.std_dev(), 0.0);
  VecQ r = VecQ::Constant(2, 0.01);
  vn.update(r, 1.0 / 120);
  EXPECT_EQ(vn.std_dev(), 0.0);
  EXPECT_EQ(vn.pairs(), 0u);
  vn.break_sequence();
  vn.update(r, 1.0 / 120);  // the first after a break pairs with nothing
  EXPECT_EQ(vn.pairs(), 0u);
  for (int k = 0; k < 100; ++k) vn.update(r, 1.0 / 120);  // a constant residual is no noise
  EXPECT_EQ(vn.std_dev(), 0.0);
  EXPECT_EQ(vn.pairs(), 100u);
}

TEST(PlanarEstimator, ReportsTheNoiseOfItsVelocityFromMarkerNoise) {
  // A ramp of two segments seen through 0.2 mm marker noise: the estimate's qdot_noise_std
  // against the rms of |qdot - truth| (no lag on a ramp: all of that error is noise).
  em::RigGeometry g;
  tb::PlanarEstimatorConfig c;
  for (int k = 0; k <= 2; ++k) c.clusters.push_back({em::backbone_marker_id(g, k), em::lateral_marker_id(g, k)});
  tb::ConfigurationEstimator est(c);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.0002f);
  const double dt = 1.0 / 120.0, v0 = 0.002, v1 = -0.001;  // rad/s: the arm creeps over 100 s
  double sum_sq = 0;
  int n = 0;
  for (int k = 0; k < 12000; ++k) {
    const double q[2] = {-0.4 + v0 * k * dt, 0.3 + v1 * k * dt};
    bn::FrameOfData f;
    em::planar_frame(g, q, f);
    for (std::uint16_t i = 0; i < f.labeled_marker_count; ++i)
      for (auto& x : f.labeled_markers[i].position) x += noise(rng);
    est.update(f, k * dt);
    const auto& e = est.estimate(k * dt);
    if (k > 6000) {
      sum_sq += (e.qdot[0] - v0) * (e.qdot[0] - v0) + (e.qdot[1] - v1) * (e.qdot[1] - v1);
      ++n;
    }
  }
  const double actual = std::sqrt(sum_sq / n);
  const double reported = est.estimate(12000 * dt).qdot_noise_std;
  EXPECT_GT(actual, 0.01) << "marker noise should show in the velocity";
  EXPECT_NEAR(reported, actual, 0.15 * actual);
}
