#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "teleop/delay/link_model.hpp"
#include "teleop/delay/stats.hpp"

using namespace teleop::delay;

namespace {
constexpr std::int64_t kPeriodNs = 1'000'000;  // 1 kHz

struct LinkRun {
  std::vector<double> delays_s;  // delivered, first copies, in send order
  std::vector<std::int64_t> releases_ns;
  std::vector<bool> lost;
  int duplicates = 0;
  int clamped = 0;
};

LinkRun run(const LinkProfile& p, int n, std::size_t bytes = 0) {
  LinkModel m(p);
  LinkRun r;
  for (int i = 0; i < n; ++i) {
    const std::int64_t t = i * kPeriodNs;
    const Verdict v = m.on_send(t, bytes);
    r.lost.push_back(v.fate != Fate::kDelivered);
    if (v.fate != Fate::kDelivered) continue;
    r.delays_s.push_back(static_cast<double>(v.release_ns[0] - t) * 1e-9);
    r.releases_ns.push_back(v.release_ns[0]);
    if (v.copies == 2) ++r.duplicates;
    if (v.order_clamped) ++r.clamped;
  }
  return r;
}

double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double quantile(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  return x[static_cast<std::size_t>(q * static_cast<double>(x.size() - 1))];
}

double lag1_autocorr(const std::vector<double>& x) {
  const double m = mean(x);
  double num = 0, den = 0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) num += (x[i] - m) * (x[i + 1] - m);
  for (double v : x) den += (v - m) * (v - m);
  return num / den;
}
}  // namespace

TEST(LinkModel, ConstantDelayIsExact) {
  LinkProfile p;
  p.delay_s = 0.3;
  const LinkRun r = run(p, 1000);
  ASSERT_EQ(r.delays_s.size(), 1000u);
  for (double d : r.delays_s) EXPECT_DOUBLE_EQ(d, 0.3);
}

TEST(LinkModel, UniformJitterMatchesMeanAndPercentiles) {
  LinkProfile p;
  p.delay_s = 0.1;
  p.jitter.kind = JitterKind::kUniform;
  p.jitter.min_s = 0.0;
  p.jitter.max_s = 0.02;
  p.allow_reorder = true;  // clamping would bias the marginal
  const LinkRun r = run(p, 200000);
  EXPECT_NEAR(mean(r.delays_s), expected_mean_delay_s(p), 1e-4);
  EXPECT_NEAR(quantile(r.delays_s, 0.5), 0.110, 2e-4);
  EXPECT_NEAR(quantile(r.delays_s, 0.99), 0.1198, 2e-4);
  EXPECT_GE(quantile(r.delays_s, 0.0), 0.1 - 1e-9);
  EXPECT_LE(quantile(r.delays_s, 1.0), 0.12 + 1e-9);
}

TEST(LinkModel, NormalJitterMatchesSigma) {
  LinkProfile p;
  p.delay_s = 0.2;
  p.jitter.kind = JitterKind::kNormal;
  p.jitter.sigma_s = 0.005;
  p.allow_reorder = true;
  const LinkRun r = run(p, 200000);
  const double m = mean(r.delays_s);
  double v = 0;
  for (double d : r.delays_s) v += (d - m) * (d - m);
  EXPECT_NEAR(m, 0.2, 1e-4);
  EXPECT_NEAR(std::sqrt(v / static_cast<double>(r.delays_s.size())), 0.005, 1e-4);
  // 97.5 % quantile of N(0.2, 0.005): 0.2 + 1.96 * 0.005
  EXPECT_NEAR(quantile(r.delays_s, 0.975), 0.2098, 3e-4);
}

TEST(LinkModel, ParetoJitterMatchesMeanAndTail) {
  LinkProfile p;
  p.delay_s = 0.05;
  p.jitter.kind = JitterKind::kPareto;
  p.jitter.scale_s = 0.004;
  p.jitter.shape = 4.0;
  p.allow_reorder = true;
  const LinkRun r = run(p, 400000);
  EXPECT_NEAR(mean(r.delays_s), expected_mean_delay_s(p), 2e-4);
  // Lomax quantile: scale ((1-q)^(-1/shape) - 1)
  const double q99 = 0.05 + 0.004 * (std::pow(0.01, -0.25) - 1.0);
  EXPECT_NEAR(quantile(r.delays_s, 0.99), q99, 3e-4);
}

TEST(LinkModel, CorrelationKeepsMarginalAndCorrelatesSuccessiveDelays) {
  LinkProfile p;
  p.delay_s = 0.1;
  p.jitter.kind = JitterKind::kUniform;
  p.jitter.max_s = 0.02;
  p.allow_reorder = true;
  const LinkRun indep = run(p, 100000);
  p.jitter.correlation = 0.9;
  const LinkRun corr = run(p, 100000);
  EXPECT_LT(std::abs(lag1_autocorr(indep.delays_s)), 0.02);
  EXPECT_GT(lag1_autocorr(corr.delays_s), 0.8);
  EXPECT_NEAR(mean(corr.delays_s), 0.11, 5e-4);  // marginal unchanged (wider tolerance: correlated samples)
}

TEST(LinkModel, IidLossRateWithinStatisticalTolerance) {
  LinkProfile p;
  p.loss.kind = LossKind::kIid;
  p.loss.p = 0.05;
  const int n = 200000;
  const LinkRun r = run(p, n);
  const double rate = 1.0 - static_cast<double>(r.delays_s.size()) / n;
  const double sigma = std::sqrt(0.05 * 0.95 / n);
  EXPECT_NEAR(rate, 0.05, 5 * sigma);
}

TEST(LinkModel, GilbertElliottLossRateAndBurstLength) {
  LinkProfile p;
  p.loss.kind = LossKind::kGilbertElliott;
  p.loss.p_good_bad = 0.01;
  p.loss.p_bad_good = 0.25;
  p.loss.loss_good = 0.0;
  p.loss.loss_bad = 1.0;
  const int n = 400000;
  const LinkRun r = run(p, n);
  int lost = 0, bursts = 0;
  for (int i = 0; i < n; ++i) {
    if (r.lost[i]) {
      ++lost;
      if (i == 0 || !r.lost[i - 1]) ++bursts;
    }
  }
  const double rate = static_cast<double>(lost) / n;
  EXPECT_NEAR(rate, expected_loss_rate(p.loss), 0.1 * expected_loss_rate(p.loss));
  // loss only in bad, always in bad: burst length is geometric with mean 1 / p_bad_good
  EXPECT_NEAR(static_cast<double>(lost) / bursts, 4.0, 0.3);
}

TEST(LinkModel, NoReorderingWhenDisallowed) {
  LinkProfile p;
  p.delay_s = 0.05;
  p.jitter.kind = JitterKind::kUniform;
  p.jitter.max_s = 0.01;  // 10 ms of jitter at 1 ms spacing: would reorder constantly
  p.allow_reorder = false;
  const LinkRun r = run(p, 20000);
  EXPECT_GT(r.clamped, 1000);
  for (std::size_t i = 1; i < r.releases_ns.size(); ++i) ASSERT_GE(r.releases_ns[i], r.releases_ns[i - 1]);
}

TEST(LinkModel, ReordersWhenAllowed) {
  LinkProfile p;
  p.delay_s = 0.05;
  p.jitter.kind = JitterKind::kUniform;
  p.jitter.max_s = 0.01;
  p.allow_reorder = true;
  const LinkRun r = run(p, 20000);
  int inversions = 0;
  for (std::size_t i = 1; i < r.releases_ns.size(); ++i) inversions += r.releases_ns[i] < r.releases_ns[i - 1];
  EXPECT_GT(inversions, 1000);
  EXPECT_EQ(r.clamped, 0);
}

TEST(LinkModel, DuplicationRateMatches) {
  LinkProfile p;
  p.duplicate_p = 0.02;
  const int n = 100000;
  const LinkRun r = run(p, n);
  EXPECT_NEAR(static_cast<double>(r.duplicates) / n, 0.02, 5 * std::sqrt(0.02 * 0.98 / n));
}

TEST(LinkModel, BandwidthCapLimitsThroughput) {
  LinkProfile p;
  p.bandwidth.rate_bytes_per_s = 100000.0;  // 100 kB/s; 200-byte samples at 1 kHz want 200 kB/s
  p.bandwidth.bucket_bytes = 400.0;
  p.bandwidth.queue_limit_s = 0.05;
  LinkModel m(p);
  int delivered = 0, dropped = 0;
  std::int64_t last_release = 0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const Verdict v = m.on_send(i * kPeriodNs, 200);
    if (v.fate == Fate::kDelivered) {
      ++delivered;
      last_release = v.release_ns[0];
    } else if (v.fate == Fate::kQueueDrop) {
      ++dropped;
    }
  }
  const double bytes_per_s = 200.0 * delivered / (static_cast<double>(last_release) * 1e-9);
  EXPECT_LE(bytes_per_s, 100000.0 * 1.01);
  EXPECT_GT(bytes_per_s, 100000.0 * 0.95);
  EXPECT_GT(dropped, n / 3);
}

TEST(LinkModel, BandwidthUnderCapAddsNoDelay) {
  LinkProfile p;
  p.delay_s = 0.01;
  p.bandwidth.rate_bytes_per_s = 1e6;
  p.bandwidth.bucket_bytes = 1500;
  const LinkRun r = run(p, 1000, 200);
  ASSERT_EQ(r.delays_s.size(), 1000u);
  for (double d : r.delays_s) EXPECT_NEAR(d, 0.01, 1e-9);
}

TEST(LinkModel, SameSeedSameDelaysOtherSeedOtherDelays) {
  LinkProfile p;
  p.delay_s = 0.1;
  p.jitter.kind = JitterKind::kNormal;
  p.jitter.sigma_s = 0.01;
  p.loss.kind = LossKind::kIid;
  p.loss.p = 0.1;
  p.seed = 42;
  const LinkRun a = run(p, 1000), b = run(p, 1000);
  p.seed = 43;
  const LinkRun c = run(p, 1000);
  EXPECT_EQ(a.delays_s, b.delays_s);
  EXPECT_NE(a.delays_s, c.delays_s);
}

TEST(LinkModel, TraceReplayedInOrderWithLossesAndWraps) {
  LinkProfile p;
  p.trace.delay_s = {0.010, 0.020, -1.0, 0.005};
  p.allow_reorder = true;
  const LinkRun r = run(p, 8);
  ASSERT_EQ(r.delays_s.size(), 6u);
  EXPECT_NEAR(r.delays_s[0], 0.010, 1e-12);
  EXPECT_NEAR(r.delays_s[1], 0.020, 1e-12);
  EXPECT_NEAR(r.delays_s[2], 0.005, 1e-12);
  EXPECT_NEAR(r.delays_s[3], 0.010, 1e-12);
  EXPECT_TRUE(r.lost[2]);
  EXPECT_TRUE(r.lost[6]);
}

TEST(LinkModel, JitterClipBoundsTheDelay) {
  LinkProfile p;
  p.delay_s = 0.1;
  p.jitter.kind = JitterKind::kPareto;
  p.jitter.scale_s = 0.01;
  p.jitter.shape = 1.5;
  p.jitter.clip_s = 0.02;
  p.allow_reorder = true;
  const LinkRun r = run(p, 50000);
  EXPECT_LE(quantile(r.delays_s, 1.0), 0.12 + 1e-9);
}
