// SessionClock: the node's clock is CLOCK_MONOTONIC + an anchor read once, so a step of the system
// clock cannot move it; shift, drift and the measured offset are exact arithmetic on top.
#include <gtest/gtest.h>

#include <cstdint>
#include <ctime>

#include "teleop/node/clock_sync.hpp"

namespace {
std::int64_t read_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

using teleop::node::SessionClock;

TEST(SessionClock, AnchorIsRealtimeMinusMonotonicAtConstruction) {
  const std::int64_t before = read_ns(CLOCK_REALTIME) - read_ns(CLOCK_MONOTONIC);
  const SessionClock c;
  const std::int64_t after = read_ns(CLOCK_REALTIME) - read_ns(CLOCK_MONOTONIC);
  // Both differences are the same up to the calls' own duration and any clock adjustment between
  // them; a second is far beyond either and far below what a wrong clock would give (decades).
  EXPECT_NEAR(static_cast<double>(c.anchor_ns()), static_cast<double>(before), 1e9);
  EXPECT_NEAR(static_cast<double>(c.anchor_ns()), static_cast<double>(after), 1e9);
}

TEST(SessionClock, ReadsMonotonicPlusAnchorPlusShiftMinusOffset) {
  SessionClock c;
  const std::int64_t m = 123'456'789'000;
  EXPECT_EQ(c.local_at(m), m + c.anchor_ns());
  c.set_shift_ns(250'000'000);
  EXPECT_EQ(c.local_at(m), m + c.anchor_ns() + 250'000'000);
  c.set_offset_ns(-3'000'000);
  EXPECT_EQ(c.now_at(m), m + c.anchor_ns() + 250'000'000 + 3'000'000);
}

TEST(SessionClock, LiveReadingFollowsMonotonicNotRealtime) {
  const SessionClock c;
  const std::int64_t m0 = read_ns(CLOCK_MONOTONIC);
  const std::int64_t l = c.local_ns();
  const std::int64_t m1 = read_ns(CLOCK_MONOTONIC);
  EXPECT_GE(l, m0 + c.anchor_ns());
  EXPECT_LE(l, m1 + c.anchor_ns());
}

TEST(SessionClock, DriftRunsTheClockFastFromWhenItIsSet) {
  SessionClock c;
  const std::int64_t t0 = read_ns(CLOCK_MONOTONIC);
  c.set_drift_ppm(500.0);
  const std::int64_t t1 = read_ns(CLOCK_MONOTONIC);
  // 10 s after the drift began the clock is 5 ms ahead (500 ppm), to within what elapsed between
  // the two readings around set_drift_ppm.
  const std::int64_t m = t1 + 10'000'000'000;
  const std::int64_t ahead = c.local_at(m) - (m + c.anchor_ns());
  EXPECT_LE(ahead, 5'000'000 + (t1 - t0));
  EXPECT_GE(ahead, 5'000'000 - 1);
  c.set_drift_ppm(0.0);
  EXPECT_EQ(c.local_at(m), m + c.anchor_ns());
}
