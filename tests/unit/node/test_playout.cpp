// InboundPlayout: the peer's states come out at the constant Tbar whatever the arrival jitter.
#include <gtest/gtest.h>

#include "teleop/node/playout.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace {

using namespace teleop;

transport::TaskSpaceState sample(std::int64_t stamp_ns, double x) {
  transport::TaskSpaceState m{};
  m.stamp_ns = stamp_ns;
  m.dim = 3;
  m.x = {x, 0.0, 0.0};
  m.xdot = {1.0, 0.0, 0.0};
  return m;
}

TEST(InboundPlayout, JitteredArrivalsComeOutAtTheConstantTbar) {
  const std::int64_t ms = 1'000'000;
  node::InboundPlayout p(0.3, 1e-3, 0.4, 3);
  model::VecX X(3), Xd(3);
  // Sample k stamped k ms (x = k), arriving after 250 + (k * 7 % 41) ms: jitter 0..40 ms, all before Tbar.
  int out = 0;
  for (std::int64_t now = 0; now < 2000 * ms; now += ms) {
    for (std::int64_t k = 0; k * ms <= now; ++k) {
      const std::int64_t arrival = k * ms + (250 + (k * 7) % 41) * ms;
      if (arrival == now) p.push(sample(k * ms, static_cast<double>(k)), arrival);
    }
    if (p.output(now, X, Xd) && now >= 400 * ms) {
      EXPECT_DOUBLE_EQ(X[0], static_cast<double>(now / ms - 300)) << now;  // exactly Tbar old
      ++out;
    }
  }
  EXPECT_GT(out, 1500);
  EXPECT_EQ(p.counters().late, 0u);
  EXPECT_NEAR(p.effective_delay().max(), 0.3, 1e-9);
}

TEST(InboundPlayout, NothingIsDueBeforeTbarAndALateSampleIsCounted) {
  const std::int64_t ms = 1'000'000;
  node::InboundPlayout p(0.3, 1e-3, 0.4, 3);
  model::VecX X = model::VecX::Constant(3, -7.0), Xd(3);
  p.push(sample(0, 1.0), 10 * ms);
  EXPECT_FALSE(p.output(200 * ms, X, Xd));
  EXPECT_EQ(X[0], -7.0);  // unchanged
  EXPECT_TRUE(p.output(300 * ms, X, Xd));
  EXPECT_EQ(X[0], 1.0);
  p.push(sample(1 * ms, 2.0), 350 * ms);  // due at 301 ms, arrived at 350 ms
  EXPECT_EQ(p.counters().late, 1u);
}

TEST(InboundPlayout, PushAndOutputAllocateNothing) {
  const std::int64_t ms = 1'000'000;
  node::InboundPlayout p(0.3, 1e-3, 0.4, 3);
  model::VecX X(3), Xd(3);
  const auto s0 = sample(0, 0.0);
  teleop::testing::AllocationScope scope;
  for (std::int64_t k = 0; k < 1000; ++k) {
    auto s = s0;
    s.stamp_ns = k * ms;
    p.push(s, k * ms + 280 * ms);
    (void)p.output(k * ms + 280 * ms, X, Xd);
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
