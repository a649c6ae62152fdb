// Delivery through both backends and across vendors: every wire type round-trips field for
// field, and a stream arrives complete and in order, for all four writer/reader pairings.
#include "support.hpp"
#include "teleop/testing/alloc_counter.hpp"

#include <limits>

namespace tp = teleop::transport;
using namespace tp::testing;

namespace {

tp::TaskSpaceState sample_state(std::uint64_t seq) {
  tp::TaskSpaceState s;
  s.role = tp::Role::follower;
  s.session_id = 0xC0FFEE;
  s.seq = seq;
  s.stamp_ns = -1234567890123456789LL;
  s.period_ns = 1'000'000;
  s.dim = 3;
  s.x = {0.125, -1e-300, 3.0 + static_cast<double>(seq)};
  s.xdot = {std::numeric_limits<double>::max(), -2.5, 1e-9};
  s.force = {-25.0, 0.0, 24.999};
  for (std::size_t i = 0; i < s.storage.size(); ++i) s.storage[i] = 0.5 * static_cast<double>(i) - 1.0;
  s.storage_count = 6;
  s.energy_in = 0.3125 + static_cast<double>(seq);  // every field crosses, across vendors
  return s;
}

tp::SessionAnnounce sample_announce() {
  tp::SessionAnnounce a;
  a.protocol_version = 7;
  a.role = tp::Role::leader;
  a.session_id = 99;
  a.dim = 2;
  a.control_rate_hz = 1000.0;
  a.lambda = 1.4;
  a.k_r = 1.0;
  a.k_J = 0.1;
  a.Tbar_r = 0.3;
  a.Tbar_s = 0.4;
  tp::set_model_name(a, "spatial_pcc_2seg/elbow3dof with a long name that fills nearly 63 chars");
  return a;
}

tp::MonitorReport sample_report() {
  tp::MonitorReport m;
  m.role = tp::Role::follower;
  m.session_id = 5;
  m.seq = 77;
  m.stamp_ns = 42;
  m.mode = 3;
  for (std::size_t i = 0; i < m.storage.size(); ++i) m.storage[i] = 10.0 + static_cast<double>(i);
  m.storage_count = 8;
  m.violation_flags = 0x80000001u;
  m.violation_count = 12;
  m.transition_count = 4;
  m.last_transition_cause = 9;
  m.inbound_delay_peak_s = 0.4375;
  return m;
}

tp::ClockSync sample_clock() {
  tp::ClockSync c;
  c.role = tp::Role::leader;
  c.id = 0xFFFFFFFFFFFFFFF0ULL;
  c.t1_ns = 1;
  c.t2_ns = -2;
  c.t3_ns = std::numeric_limits<std::int64_t>::max();
  return c;
}

class TransportDelivery : public ::testing::TestWithParam<Pairing> {
 protected:
  tp::Participant writer_side{options(GetParam().writer)};
  tp::Participant reader_side{options(GetParam().reader)};
};

}  // namespace

TEST_P(TransportDelivery, EveryTypeRoundTripsFieldForField) {
  const tp::TopicQos q = reliable_qos();
  auto ws = writer_side.make_writer<tp::TaskSpaceState>(unique_topic("rt_state"), q);
  auto wa = writer_side.make_writer<tp::SessionAnnounce>(unique_topic("rt_announce"), q);
  auto wm = writer_side.make_writer<tp::MonitorReport>(unique_topic("rt_monitor"), q);
  auto wc = writer_side.make_writer<tp::ClockSync>(unique_topic("rt_clock"), q);
  auto rs = reader_side.make_reader<tp::TaskSpaceState>(unique_topic("rt_state"), q);
  auto ra = reader_side.make_reader<tp::SessionAnnounce>(unique_topic("rt_announce"), q);
  auto rm = reader_side.make_reader<tp::MonitorReport>(unique_topic("rt_monitor"), q);
  auto rc = reader_side.make_reader<tp::ClockSync>(unique_topic("rt_clock"), q);
  ASSERT_TRUE(ws.wait_for_match(15s) && wa.wait_for_match(15s) && wm.wait_for_match(15s) && wc.wait_for_match(15s));
  ASSERT_TRUE(rs.wait_for_match(15s) && ra.wait_for_match(15s) && rm.wait_for_match(15s) && rc.wait_for_match(15s));

  ASSERT_TRUE(ws.write(sample_state(1)));
  ASSERT_TRUE(wa.write(sample_announce()));
  ASSERT_TRUE(wm.write(sample_report()));
  ASSERT_TRUE(wc.write(sample_clock()));

  tp::TaskSpaceState s;
  ASSERT_TRUE(take_within(rs, s, 10s));
  EXPECT_EQ(s, sample_state(1));
  EXPECT_EQ(s.x[1], -1e-300);
  tp::SessionAnnounce a;
  ASSERT_TRUE(take_within(ra, a, 10s));
  EXPECT_EQ(a, sample_announce());
  EXPECT_STREQ(a.model_name.data(), sample_announce().model_name.data());
  tp::MonitorReport m;
  ASSERT_TRUE(take_within(rm, m, 10s));
  EXPECT_EQ(m, sample_report());
  tp::ClockSync c;
  ASSERT_TRUE(take_within(rc, c, 10s));
  EXPECT_EQ(c, sample_clock());
  EXPECT_EQ(rs.rejects().total_rejected() + ra.rejects().total_rejected() + rm.rejects().total_rejected() +
                rc.rejects().total_rejected(),
            0u);
}

TEST_P(TransportDelivery, StreamArrivesCompleteAndInOrder) {
  const tp::TopicQos q = reliable_qos(64);
  auto w = writer_side.make_writer<tp::TaskSpaceState>(unique_topic("stream"), q);
  auto r = reader_side.make_reader<tp::TaskSpaceState>(unique_topic("stream"), q);
  ASSERT_TRUE(w.wait_for_match(15s));
  ASSERT_TRUE(r.wait_for_match(15s));
  constexpr std::uint64_t kCount = 50;  // below the reader ring's depth: nothing needs taking meanwhile
  for (std::uint64_t i = 1; i <= kCount; ++i) {
    ASSERT_TRUE(w.write(sample_state(i)));
    std::this_thread::sleep_for(1ms);
  }
  for (std::uint64_t i = 1; i <= kCount; ++i) {
    tp::TaskSpaceState s;
    ASSERT_TRUE(take_within(r, s, 10s)) << "sample " << i << " missing";
    EXPECT_EQ(s.seq, i);
    EXPECT_EQ(s.x[2], 3.0 + static_cast<double>(i));
  }
  EXPECT_EQ(r.rejects().accepted.load(), kCount);
}

INSTANTIATE_TEST_SUITE_P(AllPairings, TransportDelivery, ::testing::ValuesIn(all_pairings()), pairing_name);

TEST(TransportLoopSide, TakingSamplesDoesNotAllocate) {
  tp::Participant p(options(tp::Vendor::cyclonedds));
  tp::Participant f(options(tp::Vendor::fastdds));
  const tp::TopicQos q = reliable_qos(64);
  auto w = f.make_writer<tp::TaskSpaceState>(unique_topic("alloc"), q);
  auto r = p.make_reader<tp::TaskSpaceState>(unique_topic("alloc"), q);
  ASSERT_TRUE(w.wait_for_match(15s));
  ASSERT_TRUE(r.wait_for_match(15s));
  for (std::uint64_t i = 1; i <= 20; ++i) ASSERT_TRUE(w.write(sample_state(i)));
  ASSERT_TRUE(eventually([&] { return r.rejects().accepted.load() == 20; }, 10s));
  tp::TaskSpaceState s;
  std::uint64_t taken = 0;
  const teleop::testing::AllocationScope scope;
  for (int i = 0; i < 10; ++i) taken += r.try_take(s) ? 1 : 0;
  const bool latest = r.take_latest(s);
  const bool empty = !r.try_take(s);
  const std::uint64_t allocations = scope.count();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(taken, 10u);
  EXPECT_TRUE(latest);
  EXPECT_EQ(s.seq, 20u);
  EXPECT_TRUE(empty);
}
