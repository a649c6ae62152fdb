// The emulator's fault schedule (--fault KIND@T_S[:ARG]): every kind parses with its defaults
// and arguments, every malformed text is refused with a reason naming it, faults fall due once
// and in time order, and the serial bit flipper is reproducible at its stated rate.
#include <gtest/gtest.h>

#include <array>

#include "board.h"
#include "teleop/emulators/fault_schedule.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace em = teleop::emulators;

namespace {

em::Fault ok(const char* text) {
  std::string why;
  const auto f = em::parse_fault(text, why);
  EXPECT_TRUE(f.has_value()) << text << ": " << why;
  return f.value_or(em::Fault{});
}

std::string refused(const char* text) {
  std::string why;
  const auto f = em::parse_fault(text, why);
  EXPECT_FALSE(f.has_value()) << text;
  return why;
}

TEST(EmulatorFaultSchedule, EveryKindParsesWithItsDefaultsAndArguments) {
  auto f = ok("board_reset@6");
  EXPECT_EQ(f.kind, em::FaultKind::kBoardReset);
  EXPECT_DOUBLE_EQ(f.at_s, 6.0);
  EXPECT_EQ(f.reset_cause, TPU_RESET_WATCHDOG);
  EXPECT_EQ(ok("board_reset@1.5:external").reset_cause, TPU_RESET_EXTERNAL);
  EXPECT_EQ(ok("board_reset@1:brown_out").reset_cause, TPU_RESET_BROWN_OUT);
  EXPECT_EQ(ok("board_reset@1:power_on").reset_cause, TPU_RESET_POWER_ON);

  f = ok("valve_stuck@4");
  EXPECT_EQ(f.kind, em::FaultKind::kValveStuck);
  EXPECT_EQ(f.segment, 0);
  EXPECT_EQ(f.compartment, -1);  // whichever is driven at T
  f = ok("valve_stuck@4:2:b");
  EXPECT_EQ(f.segment, 2);
  EXPECT_EQ(f.compartment, 1);
  EXPECT_EQ(ok("valve_stuck@4:1").compartment, -1);

  f = ok("serial_corrupt@3:1e-3");
  EXPECT_EQ(f.kind, em::FaultKind::kSerialCorrupt);
  EXPECT_DOUBLE_EQ(f.probability, 1e-3);

  f = ok("mocap_drop@5:0.3");
  EXPECT_EQ(f.kind, em::FaultKind::kMocapDrop);
  EXPECT_DOUBLE_EQ(f.duration_s, 0.3);

  f = ok("marker_swap@2");
  EXPECT_EQ(f.kind, em::FaultKind::kMarkerSwap);
  EXPECT_EQ(f.marker_a, 6);
  EXPECT_EQ(f.marker_b, 7);
  f = ok("marker_swap@2:2,4");
  EXPECT_EQ(f.marker_a, 2);
  EXPECT_EQ(f.marker_b, 4);

  f = ok("natnet_version@0:3.1");
  EXPECT_EQ(f.kind, em::FaultKind::kNatNetVersion);
  EXPECT_EQ(f.version.major, 3);
  EXPECT_EQ(f.version.minor, 1);
}

TEST(EmulatorFaultSchedule, MalformedTextIsRefusedNamingTheTextAndTheReason) {
  EXPECT_NE(refused("board_reset").find("expected KIND@T_S[:ARG]"), std::string::npos);
  EXPECT_NE(refused("board_reset@").find("T_S must be a number"), std::string::npos);
  EXPECT_NE(refused("board_reset@-1").find("T_S must be a number of seconds >= 0"), std::string::npos);
  EXPECT_NE(refused("board_reset@1x").find("'1x'"), std::string::npos);
  EXPECT_NE(refused("board_reset@1:cosmic_ray").find("reset cause must be"), std::string::npos);
  EXPECT_NE(refused("valve_stuck@1:9").find("segment must be an integer in 0..5"), std::string::npos);
  EXPECT_NE(refused("valve_stuck@1:0:c").find("compartment must be a or b"), std::string::npos);
  EXPECT_NE(refused("serial_corrupt@1").find("needs the per-byte probability"), std::string::npos);
  EXPECT_NE(refused("serial_corrupt@1:0").find("probability must be in (0, 1]"), std::string::npos);
  EXPECT_NE(refused("serial_corrupt@1:1.5").find("probability must be in (0, 1]"), std::string::npos);
  EXPECT_NE(refused("mocap_drop@1").find("needs the duration"), std::string::npos);
  EXPECT_NE(refused("mocap_drop@1:-0.3").find("duration must be"), std::string::npos);
  EXPECT_NE(refused("marker_swap@1:3").find("two different marker indices"), std::string::npos);
  EXPECT_NE(refused("marker_swap@1:3,3").find("two different marker indices"), std::string::npos);
  EXPECT_NE(refused("natnet_version@1").find("needs the version"), std::string::npos);
  EXPECT_NE(refused("natnet_version@1:4.2").find("supported: 3.0, 3.1, 4.0, 4.1"), std::string::npos);
  const std::string why = refused("valve_leak@1");
  EXPECT_NE(why.find("--fault 'valve_leak@1': unknown kind 'valve_leak'"), std::string::npos) << why;
}

TEST(EmulatorFaultSchedule, FaultsFallDueOnceInTimeOrderWithoutAllocating) {
  em::FaultSchedule s({ok("mocap_drop@5:0.3"), ok("board_reset@2"), ok("marker_swap@5")});
  ASSERT_EQ(s.faults().size(), 3u);
  teleop::testing::AllocationScope scope;
  const auto none = s.due(1.999);
  auto first = s.due(2.0);
  const auto again = s.due(4.0);
  const auto last = s.due(100.0);
  const auto after = s.due(200.0);
  const auto allocations = scope.count();
  EXPECT_TRUE(none.empty());
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].kind, em::FaultKind::kBoardReset);
  EXPECT_TRUE(again.empty());
  ASSERT_EQ(last.size(), 2u);  // both at 5 s, in the order given
  EXPECT_EQ(last[0].kind, em::FaultKind::kMocapDrop);
  EXPECT_EQ(last[1].kind, em::FaultKind::kMarkerSwap);
  EXPECT_TRUE(after.empty());
  EXPECT_EQ(allocations, 0u);
}

TEST(EmulatorFaultSchedule, SerialCorruptionIsReproducibleAtItsRateAndFlipsOneBit) {
  std::array<std::uint8_t, 4096> a{}, b{};
  em::ByteCorruptor c1, c2;
  EXPECT_FALSE(c1.armed());
  EXPECT_EQ(c1.apply(a), 0u);  // unarmed: the line is clean
  c1.arm(1e-2, 7);
  c2.arm(1e-2, 7);
  std::uint32_t flips = 0;
  for (int round = 0; round < 25; ++round) {  // 102400 bytes
    a.fill(0x5a);
    b.fill(0x5a);
    flips += c1.apply(a);
    c2.apply(b);
    EXPECT_EQ(a, b) << "same seed, same flips";
    for (auto x : a) {
      const unsigned d = static_cast<unsigned>(x ^ 0x5a);
      EXPECT_TRUE(d == 0 || (d & (d - 1)) == 0) << "one bit per corrupted byte";
    }
  }
  EXPECT_EQ(c1.bytes_seen(), 102400u);
  EXPECT_EQ(c1.bytes_flipped(), flips);
  // 1024 expected of 102400; binomial sd 32: +-5 sd.
  EXPECT_GT(flips, 864u);
  EXPECT_LT(flips, 1184u);
  em::ByteCorruptor all;
  all.arm(1.0, 1);
  a.fill(0);
  EXPECT_EQ(all.apply(a), a.size());
}

}  // namespace
