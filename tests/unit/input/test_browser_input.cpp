// --input browser below the processes: the setup of the browser device, and the BrowserReader
// over a real DDS domain: what it takes into the slot and what it rejects, by reason. (The
// shaper's clutch for a pointing device is in test_command_shaper.cpp, PointingShaper.)
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "teleop/input/browser_reader.hpp"
#include "teleop/input/device_setup.hpp"
#include "teleop/sim/scenario.hpp"
#include "teleop/transport/topics.hpp"

using teleop::input::DeviceSample;
using teleop::model::VecX;
namespace tp = teleop::transport;

namespace {

constexpr int kUnitDomain = 95;  // no other test uses it

}  // namespace

TEST(DeviceSetup, BrowserIsAPointingDeviceOnButtonZeroAndRefusesAForceCommand) {
  teleop::sim::InputSpec spec;
  const auto d =
      teleop::input::resolve_device(spec, teleop::input::DeviceKind::browser, VecX::Zero(3), "f.yaml: operator.input");
  EXPECT_TRUE(d.shaper.absolute);
  EXPECT_EQ(d.shaper.engage_bit, 0);
  EXPECT_DOUBLE_EQ(d.shaper.workspace_max[2], 0.5);
  spec.command = "force";
  try {
    (void)teleop::input::resolve_device(spec, teleop::input::DeviceKind::browser, VecX::Zero(3),
                                        "f.yaml: operator.input");
    FAIL() << "a force command from the browser was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("f.yaml: operator.input.command:"), std::string::npos) << e.what();
  }
}

// The reader's thread is the DDS listener: valid commands land in the slot as positions with the
// dead-man in bit 0; NaN, wrong dimension, |target| beyond the bound, stale or future stamps and
// replayed seqs are rejected and counted; a new dashboard client is a new connection.
TEST(BrowserReader, TakesValidCommandsIntoTheSlotAndCountsEachRejectByReason) {
  teleop::input::BrowserLink link;
  link.vendor = tp::Vendor::cyclonedds;
  link.domain = kUnitDomain;
  link.qos = tp::default_qos_profile().at(tp::kQosCommand);
  teleop::input::BrowserReader reader({}, link, 3);
  tp::ParticipantOptions po;
  po.vendor = tp::Vendor::fastdds;  // the other vendor than the reader's: same type name, same wire
  po.domain_id = kUnitDomain;
  tp::Participant part(po);
  auto writer = part.make_writer<tp::OperatorCommand>(tp::topics::kOperatorCommand, link.qos);
  ASSERT_TRUE(writer.wait_for_match(std::chrono::seconds(20)));
  // And the reader's side: discovery completes on each side separately (once, in a suite run on a
  // loaded machine, the first command sent after the writer matched was not seen in 10 s).
  for (int i = 0; i < 4000 && reader.matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_GE(reader.matched(), 1);
  std::uint64_t seq = 0;
  auto send = [&](auto&& edit) {
    tp::OperatorCommand c;
    c.source_id = 7;
    c.seq = ++seq;
    c.stamp_ns = tp::realtime_ns();
    c.dim = 3;
    c.target = {0.1, 0.2, 0.3};
    c.engaged = 1;
    edit(c);
    ASSERT_TRUE(writer.write(c));
  };
  auto wait_seen = [&](std::uint64_t n) {
    auto seen = [&] {
      return reader.accepted() + reader.stale() + reader.rejected(tp::RejectReason::non_finite) +
             reader.rejected(tp::RejectReason::bad_dimension) + reader.rejected(tp::RejectReason::out_of_range) +
             reader.rejected(tp::RejectReason::old_seq) + reader.rejected(tp::RejectReason::duplicate_seq);
    };
    for (int i = 0; i < 2000 && seen() < n; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return seen();
  };
  // One at a time, each seen before the next: the reader's keep_last history must not drop one.
  std::uint64_t sent = 0;
  auto deliver = [&](auto&& edit) {
    send(edit);
    ++sent;
    ASSERT_EQ(wait_seen(sent), sent);
  };
  deliver([](tp::OperatorCommand&) {});
  DeviceSample s;
  ASSERT_TRUE(reader.slot().take(&s));
  EXPECT_TRUE(s.connected);
  EXPECT_EQ(s.buttons, 1u);
  EXPECT_DOUBLE_EQ(s.position[2], 0.3);
  EXPECT_EQ(reader.connects(), 1u);

  deliver([](tp::OperatorCommand& c) { c.target[1] = std::nan(""); });
  deliver([](tp::OperatorCommand& c) { c.dim = 2; });
  deliver([](tp::OperatorCommand& c) { c.target[0] = 10.5; });
  deliver([](tp::OperatorCommand& c) { c.engaged = 2; });
  deliver([](tp::OperatorCommand& c) { c.stamp_ns -= 2'000'000'000; });  // 2 s old
  deliver([](tp::OperatorCommand& c) { c.stamp_ns += 2'000'000'000; });  // 2 s ahead: another clock
  deliver([&](tp::OperatorCommand& c) { c.seq = 1; });                   // replayed
  EXPECT_EQ(reader.accepted(), 1u);
  EXPECT_EQ(reader.rejected(tp::RejectReason::non_finite), 1u);
  EXPECT_EQ(reader.rejected(tp::RejectReason::bad_dimension), 1u);
  EXPECT_EQ(reader.rejected(tp::RejectReason::out_of_range), 2u);
  EXPECT_EQ(reader.stale(), 2u);
  EXPECT_EQ(reader.rejected(tp::RejectReason::old_seq), 1u);
  EXPECT_FALSE(reader.slot().take(&s)) << "nothing rejected reaches the slot";

  deliver([](tp::OperatorCommand& c) {
    c.source_id = 8;
    c.engaged = 0;
    c.target = {-0.1, 0.0, 0.0};
  });
  ASSERT_TRUE(reader.slot().take(&s));
  EXPECT_EQ(reader.connects(), 2u) << "another dashboard client";
  EXPECT_EQ(s.connection, 2u);
  EXPECT_EQ(s.buttons, 0u);
  EXPECT_DOUBLE_EQ(s.position[0], -0.1);
}
