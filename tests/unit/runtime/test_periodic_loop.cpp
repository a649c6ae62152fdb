#include <gtest/gtest.h>

#include <thread>

#include "teleop/runtime/periodic_loop.hpp"
#include "teleop/testing/alloc_counter.hpp"

using teleop::runtime::LoopStats;
using teleop::runtime::PeriodicLoop;

TEST(PeriodicLoop, DeadlinesStayOnThePeriodGrid) {
  PeriodicLoop loop(1'000'000);
  loop.start();
  const auto d0 = loop.deadline_ns();
  for (int i = 1; i <= 20; ++i) {
    (void)loop.wait_next();
    // One period per tick, plus one per deadline skipped after an overrun (a loaded
    // machine may preempt the test): never off the grid, never a lost or extra period.
    const auto missed = static_cast<long long>(loop.stats().missed());
    EXPECT_EQ(loop.deadline_ns(), d0 + (i + missed) * 1'000'000LL);
  }
  EXPECT_EQ(loop.ticks(), 20u);
  EXPECT_EQ(loop.stats().count(), 20u);
}

TEST(PeriodicLoop, WakesNotBeforeItsDeadline) {
  PeriodicLoop loop(500'000);
  loop.start();
  for (int i = 0; i < 50; ++i) {
    const auto late = loop.wait_next();
    EXPECT_GE(late, 0);
    EXPECT_GE(teleop::runtime::monotonic_ns(), loop.deadline_ns());
  }
}

TEST(PeriodicLoop, AnOverrunIsCountedAndSkippedNotBurst) {
  PeriodicLoop loop(1'000'000);
  loop.start();
  (void)loop.wait_next();
  const auto before = loop.deadline_ns();
  std::this_thread::sleep_for(std::chrono::microseconds(4500));  // overrun ~4.5 periods
  (void)loop.wait_next();
  EXPECT_GE(loop.stats().missed(), 3u);
  // Re-phased onto the period grid, strictly in the future of the overrun.
  EXPECT_EQ((loop.deadline_ns() - before) % 1'000'000, 0);
  EXPECT_GE(loop.deadline_ns() - before, 4'000'000);
}

TEST(PeriodicLoop, WaitAllocatesNothing) {
  PeriodicLoop loop(200'000);
  loop.start();
  teleop::testing::AllocationScope scope;
  for (int i = 0; i < 20; ++i) (void)loop.wait_next();
  EXPECT_EQ(scope.count(), 0u);
}

TEST(LoopStats, PercentilesFromTheHistogram) {
  LoopStats s;
  for (int i = 0; i < 99; ++i) s.record(10'500, 1'000'000);  // 10.5 us -> bin 10
  s.record(2'000'000, 1'000'000);                            // one 2 ms overrun
  EXPECT_EQ(s.count(), 100u);
  EXPECT_DOUBLE_EQ(s.percentile_us(0.5), 11.0);
  EXPECT_DOUBLE_EQ(s.percentile_us(0.98), 11.0);
  EXPECT_DOUBLE_EQ(s.percentile_us(1.0), 2001.0);
  EXPECT_EQ(s.overruns(), 1u);
  EXPECT_DOUBLE_EQ(s.max_us(), 2000.0);
}

// The wake-ahead sleeps short of the deadline and spins the rest: it must still never hand a
// tick out before its deadline, stay on the grid, and allocate nothing.
TEST(PeriodicLoop, WakeAheadSpinsOntoTheDeadlineNeverBeforeIt) {
  PeriodicLoop loop(1'000'000);
  loop.set_wake_ahead_ns(300'000);
  EXPECT_EQ(loop.wake_ahead_ns(), 300'000);
  loop.start();
  const auto d0 = loop.deadline_ns();
  teleop::testing::AllocationScope scope;
  for (int i = 1; i <= 50; ++i) {
    const auto late = loop.wait_next();
    EXPECT_GE(late, 0);
    EXPECT_GE(teleop::runtime::monotonic_ns(), loop.deadline_ns());
    EXPECT_EQ((loop.deadline_ns() - d0) % 1'000'000, 0);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(PeriodicLoop, WakeAheadIsClampedToHalfAPeriodAndNeverNegative) {
  PeriodicLoop loop(1'000'000);
  loop.set_wake_ahead_ns(5'000'000);
  EXPECT_EQ(loop.wake_ahead_ns(), 500'000);  // a longer spin would be a busy loop, not a loop
  loop.set_wake_ahead_ns(-1);
  EXPECT_EQ(loop.wake_ahead_ns(), 0);
}
