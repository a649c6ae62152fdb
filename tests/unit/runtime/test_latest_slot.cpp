#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "teleop/runtime/latest_slot.hpp"
#include "teleop/testing/alloc_counter.hpp"

using teleop::runtime::LatestSlot;

namespace {
struct Sample {
  std::uint64_t seq;
  double a[8];  // every element equals seq: a torn read would show a mismatch
};
}  // namespace

TEST(LatestSlot, EmptyUntilPublishedAndEachValueTakenOnce) {
  LatestSlot<Sample> slot;
  Sample s{};
  EXPECT_FALSE(slot.take(&s));
  Sample in{7, {}};
  slot.publish(in);
  ASSERT_TRUE(slot.take(&s));
  EXPECT_EQ(s.seq, 7u);
  EXPECT_FALSE(slot.take(&s));
}

TEST(LatestSlot, ConsumerSeesOnlyTheNewest) {
  LatestSlot<Sample> slot;
  for (std::uint64_t i = 1; i <= 5; ++i) slot.publish(Sample{i, {}});
  Sample s{};
  ASSERT_TRUE(slot.take(&s));
  EXPECT_EQ(s.seq, 5u);
}

TEST(LatestSlot, ConcurrentHandOffIsNeverTornAndMonotonic) {
  LatestSlot<Sample> slot;
  constexpr std::uint64_t kN = 200000;
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kN; ++i) {
      Sample s{i, {}};
      for (double& x : s.a) x = static_cast<double>(i);
      slot.publish(s);
    }
    done = true;
  });
  std::uint64_t last = 0, taken = 0, torn = 0, backwards = 0;
  Sample s{};
  // `done` is read before the take: once it was true, every publish happened, so a failed take
  // means the newest sample was already seen. (The loop used to take in its condition and drop
  // that sample, which failed the last == kN check once in the session-3 CI runs.)
  for (;;) {
    const bool finished = done.load();
    if (!slot.take(&s)) {
      if (finished) break;
      continue;
    }
    ++taken;
    for (double x : s.a) torn += (x != static_cast<double>(s.seq)) ? 1 : 0;
    backwards += (s.seq <= last) ? 1 : 0;
    last = s.seq;
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(taken, 0u);
  EXPECT_EQ(last, kN);
}

TEST(LatestSlot, PublishAndTakeAllocateNothing) {
  LatestSlot<Sample> slot;
  Sample s{};
  teleop::testing::AllocationScope scope;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    slot.publish(Sample{i, {}});
    (void)slot.take(&s);
  }
  EXPECT_EQ(scope.count(), 0u);
}
