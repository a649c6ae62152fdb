#include <gtest/gtest.h>

#include <Eigen/Core>

#include "teleop/delay/delay_line.hpp"
#include "teleop/model/types.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop::delay;

TEST(DelayLine, ReleasesAtScheduledTimesInOrder) {
  LinkProfile p;
  p.delay_s = 0.003;
  p.jitter.kind = JitterKind::kUniform;
  p.jitter.max_s = 0.004;
  p.allow_reorder = true;
  DelayLine<int> line(p, 64);
  std::int64_t last = INT64_MIN;
  int got = 0;
  for (int tick = 0; tick < 2000; ++tick) {
    const std::int64_t now = tick * 100'000;  // 10 kHz polling, samples every 1 ms
    if (tick % 10 == 0 && tick < 1000) {
      ASSERT_EQ(line.push(now, tick), PushResult::kQueued);
    }
    while (auto r = line.pop(now)) {
      EXPECT_LE(r->release_ns, now);
      EXPECT_GE(r->release_ns, last);
      EXPECT_GE(r->release_ns - r->send_ns, 3'000'000);
      EXPECT_LE(r->release_ns - r->send_ns, 7'000'000);
      last = r->release_ns;
      ++got;
    }
  }
  EXPECT_EQ(got, 100);
  EXPECT_EQ(line.counters().delivered, 100u);
  EXPECT_NEAR(line.delay_histogram().mean(), 0.005, 0.0006);
}

TEST(DelayLine, OverflowIsCountedNotWritten) {
  LinkProfile p;
  p.delay_s = 1.0;
  DelayLine<int> line(p, 4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(line.push(i, i), PushResult::kQueued);
  EXPECT_EQ(line.push(5, 5), PushResult::kOverflow);
  EXPECT_EQ(line.counters().overflow, 1u);
  EXPECT_EQ(line.size(), 4u);
}

TEST(DelayLine, DuplicateArrivesTwice) {
  LinkProfile p;
  p.duplicate_p = 1.0;
  p.duplicate_gap_s = 0.001;
  DelayLine<int> line(p, 8);
  ASSERT_EQ(line.push(0, 7), PushResult::kQueued);
  auto a = line.pop(0);
  ASSERT_TRUE(a);
  EXPECT_FALSE(line.pop(999'999));
  auto b = line.pop(1'000'000);
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->duplicate);
  EXPECT_EQ(b->sample, 7);
}

TEST(DelayLine, PushAndPopAllocateNothing) {
  LinkProfile p;
  p.delay_s = 0.01;
  p.jitter.kind = JitterKind::kNormal;
  p.jitter.sigma_s = 0.002;
  p.loss.kind = LossKind::kGilbertElliott;
  p.loss.p_good_bad = 0.01;
  p.loss.p_bad_good = 0.3;
  p.duplicate_p = 0.01;
  p.bandwidth.rate_bytes_per_s = 1e6;
  p.bandwidth.bucket_bytes = 2000;
  DelayLine<teleop::model::VecX> line(p, 256);
  teleop::model::VecX x(3);
  x << 1, 2, 3;
  teleop::testing::AllocationScope scope;
  int got = 0;
  for (int i = 0; i < 5000; ++i) {
    (void)line.push(i * 1'000'000LL, x, 100);
    while (auto r = line.pop(i * 1'000'000LL)) got += static_cast<int>(r->sample.size());
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(got, 0);
}
