#include <gtest/gtest.h>

#include "teleop/node/stream.hpp"

namespace {
using namespace teleop;
constexpr std::int64_t kP = 1'000'000;  // 1 ms
constexpr std::int64_t kT0 = 1'000'000'000'000;

transport::TaskSpaceState at(std::uint64_t seq, std::int64_t origin = kT0) {
  transport::TaskSpaceState s{};
  s.seq = seq;
  s.stamp_ns = origin + static_cast<std::int64_t>(seq - 1) * kP;
  return s;
}

TEST(InboundStream, FirstSampleStartsAStreamAndGivesItsOrigin) {
  node::InboundStream st(kP, 500 * kP);
  const auto v = st.accept(at(40), at(40).stamp_ns + 300 * kP);
  EXPECT_TRUE(v.accepted);
  EXPECT_TRUE(v.new_stream);
  EXPECT_EQ(st.origin_ns(), kT0);
  EXPECT_NEAR(v.age_s, 0.3, 1e-12);
}

TEST(InboundStream, DuplicatesAndOlderSamplesAreRejectedByReason) {
  node::InboundStream st(kP, 500 * kP);
  ASSERT_TRUE(st.accept(at(10), at(10).stamp_ns).accepted);
  EXPECT_FALSE(st.accept(at(10), at(10).stamp_ns).accepted);
  EXPECT_FALSE(st.accept(at(9), at(10).stamp_ns).accepted);
  EXPECT_TRUE(st.accept(at(12), at(12).stamp_ns).accepted);
  EXPECT_EQ(st.rejected(node::StreamReject::duplicate_seq), 1u);
  EXPECT_EQ(st.rejected(node::StreamReject::old_seq), 1u);
}

TEST(InboundStream, TooLateSamplesAreRejected) {
  node::InboundStream st(kP, 500 * kP);
  EXPECT_FALSE(st.accept(at(10), at(10).stamp_ns + 501 * kP).accepted);
  EXPECT_EQ(st.rejected(node::StreamReject::too_late), 1u);
  EXPECT_TRUE(st.accept(at(11), at(11).stamp_ns + 499 * kP).accepted);
}

TEST(InboundStream, SamplesFromBeyondTheMarginInTheFutureAreRejected) {
  // A peer whose clock is 0.5 s ahead (or a receiver whose clock stepped back): its samples would
  // be applied 0.5 s before their time. Within the margin they are a clock offset, and pass.
  node::InboundStream st(kP, 500 * kP, 100 * kP);
  EXPECT_FALSE(st.accept(at(10), at(10).stamp_ns - 480 * kP).accepted);
  EXPECT_EQ(st.rejected(node::StreamReject::from_future), 1u);
  EXPECT_FALSE(st.started());  // a rejected sample does not start a stream
  EXPECT_TRUE(st.accept(at(11), at(11).stamp_ns - 99 * kP).accepted);
  EXPECT_EQ(st.rejected(node::StreamReject::too_late), 0u);
}

TEST(InboundStream, ARestartedPeerIsANewStreamAndItsLowSeqIsAccepted) {
  node::InboundStream st(kP, 500 * kP);
  ASSERT_TRUE(st.accept(at(5000), at(5000).stamp_ns).accepted);
  const std::int64_t later = kT0 + 20'000 * kP;
  const auto v = st.accept(at(1, later), later);
  EXPECT_TRUE(v.accepted);
  EXPECT_TRUE(v.new_stream);
  EXPECT_EQ(st.streams(), 2u);
  // A late straggler of the old stream is now old.
  EXPECT_FALSE(st.accept(at(5001), later).accepted);
}

TEST(InboundStream, SeqZeroIsNeverAccepted) {
  node::InboundStream st(kP, 500 * kP);
  transport::TaskSpaceState s{};
  s.seq = 0;
  s.stamp_ns = kT0;
  EXPECT_FALSE(st.accept(s, kT0).accepted);
}

}  // namespace
