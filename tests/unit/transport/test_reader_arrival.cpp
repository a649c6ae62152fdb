// The reader's receive path stamps each accepted sample with its arrival on the listener thread,
// from the clock the reader was given (a node's session clock) or CLOCK_MONOTONIC, and queues
// the pair: the node and the relay read Sample<T> instead of keeping stamped rings of their own.
#include <gtest/gtest.h>

#include <ctime>
#include <limits>

#include "teleop/transport/participant.hpp"

namespace tp = teleop::transport;

namespace {

tp::TaskSpaceState state(std::uint64_t seq) {
  tp::TaskSpaceState s{};
  s.role = tp::Role::leader;
  s.dim = 2;
  s.seq = seq;
  s.x = {0.1, 0.2};
  return s;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

TEST(ReaderArrival, EachSampleCarriesTheReadersClockAtItsArrival) {
  std::int64_t fake_now = 1'000;
  tp::ReaderOptions ro;
  ro.arrival_clock =
      tp::ArrivalClock{[](const void* c) noexcept { return *static_cast<const std::int64_t*>(c); }, &fake_now};
  tp::detail::ReaderCore<tp::TaskSpaceState, 4> core(ro, {});
  for (std::uint64_t k = 1; k <= 3; ++k) {
    fake_now = 1'000 * static_cast<std::int64_t>(k);
    const tp::TaskSpaceState s = state(k);
    core.on_sample(&s, 7);
  }
  tp::Sample<tp::TaskSpaceState> out;
  for (std::uint64_t k = 1; k <= 3; ++k) {
    ASSERT_TRUE(core.ring_.try_pop(out));
    EXPECT_EQ(out.msg.seq, k);
    EXPECT_EQ(out.arrival_ns, 1'000 * static_cast<std::int64_t>(k));  // its own arrival, not the taker's time
  }
  EXPECT_FALSE(core.ring_.try_pop(out));
}

TEST(ReaderArrival, DefaultClockIsMonotonicAndAFullRingCountsQueueFull) {
  tp::detail::ReaderCore<tp::TaskSpaceState, 2> core(tp::ReaderOptions{}, {});
  const std::int64_t before = monotonic_ns();
  for (std::uint64_t k = 1; k <= 3; ++k) {
    const tp::TaskSpaceState s = state(k);
    core.on_sample(&s, 7);
  }
  const std::int64_t after = monotonic_ns();
  EXPECT_EQ(core.rejects_.count(tp::RejectReason::queue_full), 1u);  // capacity 2: the third is refused
  tp::Sample<tp::TaskSpaceState> out;
  ASSERT_TRUE(core.ring_.try_pop(out));
  EXPECT_GE(out.arrival_ns, before);
  EXPECT_LE(out.arrival_ns, after);
}

TEST(ReaderArrival, AnInvalidSampleIsCountedAndNotQueued) {
  tp::detail::ReaderCore<tp::TaskSpaceState, 4> core(tp::ReaderOptions{}, {});
  tp::TaskSpaceState bad = state(1);
  bad.x[0] = std::numeric_limits<double>::quiet_NaN();
  core.on_sample(&bad, 7);
  tp::Sample<tp::TaskSpaceState> out;
  EXPECT_FALSE(core.ring_.try_pop(out));
  EXPECT_EQ(core.rejects_.count(tp::RejectReason::non_finite), 1u);
}
