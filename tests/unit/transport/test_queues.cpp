// The lock-free hand-offs: SPSC ring (listener -> loop) and MPMC event queue.
#include "teleop/transport/mpmc_queue.hpp"
#include "teleop/transport/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace tp = teleop::transport;

TEST(TransportSpscRing, PopsInOrderAndRefusesWhenFull) {
  tp::SpscRing<int, 4> r;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.try_push(i));
  EXPECT_FALSE(r.try_push(99));
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.try_pop(v));
}

TEST(TransportSpscRing, ConsumeInPlaceAndLatestReleaseWhatTheyRead) {
  tp::SpscRing<int, 8> r;
  int seen = -1;
  EXPECT_FALSE(r.try_consume([&](const int& v) { seen = v; }));
  EXPECT_FALSE(r.consume_latest([&](const int& v) { seen = v; }));
  EXPECT_EQ(seen, -1);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(r.try_push(i));
  ASSERT_TRUE(r.try_consume([&](const int& v) { seen = v; }));
  EXPECT_EQ(seen, 0);
  EXPECT_EQ(r.size(), 4u);
  ASSERT_TRUE(r.consume_latest([&](const int& v) { seen = v; }));
  EXPECT_EQ(seen, 4);
  EXPECT_EQ(r.size(), 0u);
  // Wrapped around the end: the newest is still the last pushed.
  for (int i = 10; i < 17; ++i) ASSERT_TRUE(r.try_push(i));
  ASSERT_TRUE(r.consume_latest([&](const int& v) { seen = v; }));
  EXPECT_EQ(seen, 16);
  EXPECT_TRUE(r.try_push(20));
  ASSERT_TRUE(r.try_consume([&](const int& v) { seen = v; }));
  EXPECT_EQ(seen, 20);
}

TEST(TransportSpscRing, TransfersEveryItemInOrderAcrossThreads) {
  tp::SpscRing<std::uint64_t, 64> r;
  constexpr std::uint64_t kN = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN;) {
      if (r.try_push(i)) ++i;
    }
  });
  std::uint64_t expected = 0, v = 0;
  while (expected < kN) {
    if (r.try_pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    }
  }
  producer.join();
}

TEST(TransportMpmcQueue, RefusesWhenFullAndKeepsEveryItemFromSeveralProducers) {
  tp::MpmcQueue<int, 4> small;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(small.try_push(i));
  EXPECT_FALSE(small.try_push(4));

  tp::MpmcQueue<int, 1024> q;
  constexpr int kPerThread = 20000;
  std::vector<int> seen(2 * kPerThread, 0);
  std::thread a([&] {
    for (int i = 0; i < kPerThread;)
      if (q.try_push(i)) ++i;
  });
  std::thread b([&] {
    for (int i = kPerThread; i < 2 * kPerThread;)
      if (q.try_push(i)) ++i;
  });
  int got = 0, v = 0;
  while (got < 2 * kPerThread) {
    if (q.try_pop(v)) {
      ++seen[static_cast<std::size_t>(v)];
      ++got;
    }
  }
  a.join();
  b.join();
  for (int c : seen) ASSERT_EQ(c, 1);
}
