#include <gtest/gtest.h>

#include <cmath>

#include "teleop/monitor/windowed_integral.hpp"

using teleop::monitor::WindowedIntegral;

namespace {
double f(double t) { return std::pow(std::sin(3.0 * t) + 0.5 * std::cos(7.0 * t), 2) + 0.2; }

// Brute force: composite Simpson on [max(0, t - T), t] with a fine grid.
void brute(double t, double T, double& plain, double& weighted) {
  const double a = std::max(0.0, t - T);
  const int n = 20000;
  const double h = (t - a) / n;
  plain = weighted = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double s = a + i * h;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    plain += w * f(s);
    weighted += w * (s - t + T) * f(s);
  }
  plain *= h / 3.0;
  weighted *= h / 3.0;
}
}  // namespace

TEST(WindowedIntegral, MatchesBruteForceQuadratureWithinTrapezoidError) {
  const double T = 0.4, h = 1e-3;
  WindowedIntegral wi(T, 410);
  double worst_p = 0, worst_w = 0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * h;
    wi.push(t, f(t));
    if (k % 97 != 0 || k == 0) continue;
    double p, w;
    brute(t, T, p, w);
    worst_p = std::max(worst_p, std::abs(wi.plain() - p));
    worst_w = std::max(worst_w, std::abs(wi.weighted() - w));
  }
  // Trapezoid bound T h^2 max|f''| / 12 with max|f''| < 2 * (3 + 3.5)^2 * 1.5^2 ~ 190.
  const double bound = T * h * h * 190.0 / 12.0;
  EXPECT_LT(worst_p, bound);
  EXPECT_LT(worst_w, T * bound);
  EXPECT_GT(wi.plain(), 0.1);  // not trivially zero
  EXPECT_FALSE(wi.truncated());
}

TEST(WindowedIntegral, ExactForPiecewiseLinearSamplesAtIrregularTimes) {
  // f linear in t is integrated exactly by the trapezoid, including the clipped segment.
  WindowedIntegral wi(0.1, 256);
  double t = 0.0;
  for (int k = 0; k < 500; ++k) {
    t += 1e-3 * (1.0 + 0.5 * std::sin(k));  // irregular spacing
    wi.push(t, 2.0 + 3.0 * t);
  }
  const double a = t - 0.1;
  const double plain = (2.0 * 0.1) + 1.5 * (t * t - a * a);
  // int (s - a)(2 + 3 s) ds over [a, t]
  const auto F = [a](double s) {
    return (s - a) * (s - a) / 2.0 * (2.0 + 3.0 * a) + 3.0 * (s - a) * (s - a) * (s - a) / 3.0;
  };
  ASSERT_FALSE(wi.truncated());
  EXPECT_NEAR(wi.plain(), plain, 1e-11);
  EXPECT_NEAR(wi.weighted(), F(t) - F(a), 1e-11);
}

TEST(WindowedIntegral, LongRunsStayAccurate) {
  // 2 hours at 1 kHz: running sums, reference rebasing and periodic recompute keep it exact.
  WindowedIntegral wi(0.3, 310);
  const double h = 1e-3;
  for (long k = 0; k < 7'200'000; ++k) wi.push(k * h, 1.0);
  EXPECT_NEAR(wi.plain(), 0.3, 1e-9);
  EXPECT_NEAR(wi.weighted(), 0.045, 1e-9);  // int_0^T s ds
}

TEST(WindowedIntegral, TooSmallCapacityIsReported) {
  WindowedIntegral wi(0.5, 100);
  for (int k = 0; k < 1000; ++k) wi.push(k * 1e-3, 1.0);
  EXPECT_TRUE(wi.truncated());
}
