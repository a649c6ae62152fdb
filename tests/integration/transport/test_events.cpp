// Transport events are surfaced, never silent: incompatible QoS (with the policy), lost peer,
// missed deadline; wait_for_match times out cleanly; invalid samples are rejected and counted.
#include "support.hpp"

#include <cmath>
#include <optional>

namespace tp = teleop::transport;
using namespace tp::testing;

namespace {

class TransportEvents : public ::testing::TestWithParam<Pairing> {
 protected:
  tp::Participant writer_side{options(GetParam().writer)};
  tp::Participant reader_side{options(GetParam().reader)};
  EventLog writer_events{writer_side};
  EventLog reader_events{reader_side};
};

tp::TaskSpaceState state(std::uint64_t seq) {
  tp::TaskSpaceState s;
  s.role = tp::Role::leader;
  s.seq = seq;
  s.dim = 3;
  s.x = {static_cast<double>(seq), 0.0, 0.0};
  return s;
}

}  // namespace

TEST_P(TransportEvents, ReliableReaderAgainstBestEffortWriterIsReportedWithThePolicy) {
  tp::TopicQos wq = reliable_qos();
  wq.reliability = tp::Reliability::best_effort;
  wq.durability = tp::Durability::volatile_;
  tp::TopicQos rq = reliable_qos();
  rq.durability = tp::Durability::volatile_;
  const std::string topic = unique_topic("mismatch");
  auto w = writer_side.make_writer<tp::TaskSpaceState>(topic, wq);
  auto r = reader_side.make_reader<tp::TaskSpaceState>(topic, rq);
  tp::Event e;
  ASSERT_TRUE(reader_events.wait_for(tp::EventKind::requested_incompatible_qos, topic, 15s, &e));
  EXPECT_STREQ(e.policy.data(), "RELIABILITY");
  EXPECT_GE(r.counters().count(tp::EventKind::requested_incompatible_qos), 1u);
  ASSERT_TRUE(writer_events.wait_for(tp::EventKind::offered_incompatible_qos, topic, 15s, &e));
  EXPECT_STREQ(e.policy.data(), "RELIABILITY");
  EXPECT_EQ(w.matched(), 0);
  EXPECT_EQ(r.matched(), 0);
}

TEST_P(TransportEvents, LostPeerIsReported) {
  // Same vendor: the reader is unmatched at once. Cyclone writer -> Fast DDS reader: Fast DDS
  // ignores Cyclone's endpoint disposal, so the peer is lost through the liveliness lease.
  tp::TopicQos q = reliable_qos();
  q.lease_ns = 500'000'000;
  const std::string topic = unique_topic("lost_peer");
  std::optional<tp::Writer<tp::TaskSpaceState>> w(writer_side.make_writer<tp::TaskSpaceState>(topic, q));
  auto r = reader_side.make_reader<tp::TaskSpaceState>(topic, q);
  ASSERT_TRUE(r.wait_for_match(15s));
  ASSERT_TRUE(w->write(state(1)));
  tp::TaskSpaceState s;
  ASSERT_TRUE(take_within(r, s, 10s));
  ASSERT_TRUE(reader_events.wait_for(tp::EventKind::reader_matched, topic, 5s));
  w.reset();
  tp::Event e;
  if (GetParam().writer == tp::Vendor::cyclonedds && GetParam().reader == tp::Vendor::fastdds) {
    ASSERT_TRUE(reader_events.wait_for_if(
        [&](const tp::Event& ev) {
          return topic == ev.topic.data() && ev.kind == tp::EventKind::liveliness_changed && ev.current_count == 0;
        },
        15s, &e));
  } else {
    ASSERT_TRUE(reader_events.wait_for(tp::EventKind::reader_unmatched, topic, 15s, &e));
    EXPECT_EQ(e.current_count, 0);
    EXPECT_EQ(r.matched(), 0);
  }
  EXPECT_TRUE(eventually([&] { return r.counters().alive_writers.load() == 0; }, 5s));
}

TEST_P(TransportEvents, MissedDeadlineIsReportedOnBothSides) {
  tp::TopicQos q = reliable_qos();
  q.deadline_ns = 20'000'000;
  const std::string topic = unique_topic("deadline");
  auto w = writer_side.make_writer<tp::TaskSpaceState>(topic, q);
  auto r = reader_side.make_reader<tp::TaskSpaceState>(topic, q);
  ASSERT_TRUE(w.wait_for_match(15s));
  ASSERT_TRUE(r.wait_for_match(15s));
  ASSERT_TRUE(w.write(state(1)));  // then silence
  EXPECT_TRUE(reader_events.wait_for(tp::EventKind::requested_deadline_missed, topic, 10s));
  EXPECT_TRUE(writer_events.wait_for(tp::EventKind::offered_deadline_missed, topic, 10s));
}

TEST_P(TransportEvents, InvalidSamplesAreRejectedAndCountedByReason) {
  const std::string topic = unique_topic("invalid");
  auto w = writer_side.make_writer<tp::TaskSpaceState>(topic, reliable_qos());
  tp::ReaderOptions ro;
  ro.rules.expected_role = tp::Role::leader;
  ro.rules.max_abs = 1000.0;
  auto r = reader_side.make_reader<tp::TaskSpaceState>(topic, reliable_qos(), ro);
  ASSERT_TRUE(w.wait_for_match(15s));
  ASSERT_TRUE(r.wait_for_match(15s));

  tp::TaskSpaceState nan = state(2);
  nan.xdot[1] = std::nan("");
  tp::TaskSpaceState bad_dim = state(3);
  bad_dim.dim = 4;
  tp::TaskSpaceState wrong_role = state(4);
  wrong_role.role = tp::Role::follower;
  tp::TaskSpaceState huge = state(5);
  huge.force[0] = 1e6;
  const std::vector<tp::TaskSpaceState> sent = {
      state(1), nan, bad_dim, wrong_role, huge, state(6), state(6) /*duplicate*/, state(3) /*old*/, state(8)};
  for (const auto& s : sent) ASSERT_TRUE(w.write(s));

  std::vector<std::uint64_t> accepted;
  ASSERT_TRUE(eventually(
      [&] {
        tp::TaskSpaceState s;
        while (r.try_take(s)) accepted.push_back(s.seq);
        return accepted.size() >= 3 && r.rejects().total_rejected() >= 6;
      },
      15s));
  EXPECT_EQ(accepted, (std::vector<std::uint64_t>{1, 6, 8}));
  EXPECT_EQ(r.rejects().count(tp::RejectReason::non_finite), 1u);
  EXPECT_EQ(r.rejects().count(tp::RejectReason::bad_dimension), 1u);
  EXPECT_EQ(r.rejects().count(tp::RejectReason::wrong_role), 1u);
  EXPECT_EQ(r.rejects().count(tp::RejectReason::out_of_range), 1u);
  EXPECT_EQ(r.rejects().count(tp::RejectReason::duplicate_seq), 1u);
  EXPECT_EQ(r.rejects().count(tp::RejectReason::old_seq), 1u);
  EXPECT_EQ(r.rejects().accepted.load(), 3u);
}

INSTANTIATE_TEST_SUITE_P(AllPairings, TransportEvents, ::testing::ValuesIn(all_pairings()), pairing_name);

class TransportMatchTimeout : public ::testing::TestWithParam<tp::Vendor> {};

TEST_P(TransportMatchTimeout, WaitForMatchReturnsFalseWhenNobodyIsThere) {
  tp::Participant p(options(GetParam()));
  auto w = p.make_writer<tp::TaskSpaceState>(unique_topic("nobody_reads"), reliable_qos());
  auto r = p.make_reader<tp::ClockSync>(unique_topic("nobody_writes"), reliable_qos());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(w.wait_for_match(300ms));
  EXPECT_FALSE(r.wait_for_match(300ms));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 600ms);  // it waited, then gave up
  EXPECT_EQ(w.matched(), 0);
  tp::ClockSync c;
  EXPECT_FALSE(r.try_take(c));
}

INSTANTIATE_TEST_SUITE_P(BothVendors, TransportMatchTimeout,
                         ::testing::Values(tp::Vendor::fastdds, tp::Vendor::cyclonedds),
                         [](const auto& i) { return std::string(tp::to_string(i.param)); });
