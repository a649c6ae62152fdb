// The firmware's board logic (bridge/firmware/board.c), built for the host: watchdog,
// fault latch, clamp, rate limit, one active compartment, over-pressure trip.
#include <gtest/gtest.h>

#include <vector>

#include "board.h"
#include "teleop/bridge/protocol.hpp"
#include "tpu_vectors.h"

namespace tb = teleop::bridge;

namespace {

struct Harness {
  tpu_board b{};
  std::vector<tpu_message> out;
  tb::Deframer host_rx;
  std::uint32_t now{0};
  std::uint16_t seq{0};

  static void write(void* ctx, const std::uint8_t* bytes, std::size_t n) {
    auto* h = static_cast<Harness*>(ctx);
    for (std::size_t i = 0; i < n; ++i) {
      tpu_message m;
      if (h->host_rx.push(bytes[i], m).kind == tb::DeframeKind::kMessage) h->out.push_back(m);
    }
  }
  explicit Harness(std::uint8_t reset_cause = TPU_RESET_EXTERNAL) {
    tpu_board_init(&b, reset_cause, now, &Harness::write, this);
  }
  void send(tpu_message m) {
    m.seq = seq++;
    tb::WireBuffer buf;
    for (auto byte : tb::encode(m, buf)) tpu_board_rx_byte(&b, byte, now);
  }
  void duties(std::initializer_list<double> d) {
    tpu_message m = tb::make_message(TPU_SET_DUTIES, 0);
    m.body.set_duties.count = static_cast<std::uint8_t>(d.size());
    int i = 0;
    for (double x : d) m.body.set_duties.duty[i++] = tb::duty_to_wire(x);
    send(m);
  }
  void simple(tpu_type t) { send(tb::make_message(t, 0)); }
  void run_ms(std::uint32_t ms) {
    for (std::uint32_t i = 0; i < ms; ++i) {
      ++now;
      tpu_board_poll(&b, now);
    }
  }
  int count(std::uint8_t type) const {
    int n = 0;
    for (const auto& m : out) n += m.type == type;
    return n;
  }
  const tpu_message* last(std::uint8_t type) const {
    for (auto it = out.rbegin(); it != out.rend(); ++it)
      if (it->type == type) return &*it;
    return nullptr;
  }
};

}  // namespace

TEST(Board, SendsHelloWithResetCauseOnBoot) {
  Harness h(TPU_RESET_EXTERNAL);
  ASSERT_EQ(h.count(TPU_HELLO), 1);
  EXPECT_EQ(h.out[0].body.hello.reset_cause, TPU_RESET_EXTERNAL);
  EXPECT_EQ(h.out[0].body.hello.protocol_version, TPU_PROTOCOL_VERSION);
  EXPECT_EQ(h.out[0].body.hello.fault_bits, 0);
}

TEST(Board, WatchdogResetLatchesFaultUntilCleared) {
  Harness h(TPU_RESET_WATCHDOG);
  EXPECT_EQ(h.b.fault_bits, TPU_FAULT_WDT_RESET);
  h.duties({0.5, 0, 0});
  ASSERT_NE(h.last(TPU_NACK), nullptr);
  EXPECT_EQ(h.last(TPU_NACK)->body.ack.reason, TPU_NACK_FAULT_LATCHED);
  h.simple(TPU_CLEAR_FAULT);
  EXPECT_EQ(h.b.fault_bits, 0);
  EXPECT_EQ(h.last(TPU_ACK)->body.ack.type, TPU_CLEAR_FAULT);
}

TEST(Board, VentsAndLatchesOnHostSilence) {
  Harness h;
  h.duties({0.6, -0.4, 0});
  for (int i = 0; i < 10; ++i) {  // host alive at 50 Hz: no fault
    h.run_ms(20);
    h.simple(TPU_HEARTBEAT);
  }
  EXPECT_EQ(h.b.fault_bits, 0);
  EXPECT_GT(h.b.channel_duty[0], 0);
  EXPECT_EQ(h.b.supply_open, 1);
  h.run_ms(199);
  EXPECT_EQ(h.b.fault_bits, 0) << "fired before the 200 ms timeout";
  h.run_ms(2);
  EXPECT_EQ(h.b.fault_bits, TPU_FAULT_HOST_SILENT);
  for (auto d : h.b.channel_duty) EXPECT_EQ(d, 0);
  EXPECT_EQ(h.b.supply_open, 0);
  h.simple(TPU_HEARTBEAT);  // the host coming back does not clear the latch
  h.run_ms(20);
  EXPECT_EQ(h.b.fault_bits, TPU_FAULT_HOST_SILENT);
  EXPECT_EQ(h.last(TPU_TELEMETRY)->body.telemetry.fault_bits, TPU_FAULT_HOST_SILENT);
}

TEST(Board, WatchdogIsNotArmedBeforeTheFirstFrame) {
  Harness h;
  h.run_ms(1000);
  EXPECT_EQ(h.b.fault_bits, 0);
  EXPECT_EQ(h.b.supply_open, 0);
}

TEST(Board, DutyIsRateLimitedAndClamped) {
  Harness h;
  tpu_message c = tb::make_message(TPU_CONFIGURE, 0);
  c.body.configure = {100, 200, 1450, 8000, 1000, 3};
  h.send(c);
  h.duties({1.0, 0, 0});
  h.run_ms(10);
  EXPECT_EQ(h.b.applied[0], 1000);  // one 10 ms step
  h.run_ms(30);
  EXPECT_EQ(h.b.applied[0], 4000);
  h.simple(TPU_HEARTBEAT);
  h.run_ms(100);
  EXPECT_EQ(h.b.applied[0], 8000);  // clamped at duty_limit
  EXPECT_EQ(h.b.channel_duty[0], 8000);
}

TEST(Board, SignChangeNeverDrivesBothCompartments) {
  Harness h;
  h.duties({1.0, 0, 0});
  h.run_ms(150);
  h.duties({-1.0, 0, 0});
  bool saw_b = false;
  for (int i = 0; i < 300; ++i) {
    h.run_ms(1);
    if (i % 20 == 0) h.simple(TPU_HEARTBEAT);
    EXPECT_FALSE(h.b.channel_duty[0] > 0 && h.b.channel_duty[1] > 0);
    saw_b |= h.b.channel_duty[1] > 0;
  }
  EXPECT_TRUE(saw_b);
  EXPECT_EQ(h.b.channel_duty[0], 0);
  EXPECT_EQ(h.b.channel_duty[1], TPU_DUTY_FULL);
}

TEST(Board, OverPressureTripsAndVents) {
  Harness h;
  h.duties({0.5, 0.5, 0.5});
  h.run_ms(50);
  h.b.pressure[3] = 1451;
  h.run_ms(1);
  EXPECT_EQ(h.b.fault_bits, TPU_FAULT_OVER_PRESSURE);
  for (auto d : h.b.channel_duty) EXPECT_EQ(d, 0);
}

TEST(Board, VentAllLatchesAndAcks) {
  Harness h;
  h.duties({0.5, 0, 0});
  h.run_ms(20);
  h.simple(TPU_VENT_ALL);
  EXPECT_EQ(h.b.fault_bits, TPU_FAULT_VENT_COMMANDED);
  EXPECT_EQ(h.last(TPU_ACK)->body.ack.type, TPU_VENT_ALL);
  EXPECT_EQ(h.b.channel_duty[0], 0);
}

TEST(Board, NacksWrongSegmentCountAndBadConfig) {
  Harness h;
  h.duties({0.1, 0.1});
  EXPECT_EQ(h.last(TPU_NACK)->body.ack.reason, TPU_NACK_BAD_VALUE);
  tpu_message c = tb::make_message(TPU_CONFIGURE, 0);
  c.body.configure = {10, 200, 1450, 8000, 1000, 3};  // 10 Hz is below the timer's range
  h.send(c);
  EXPECT_EQ(h.last(TPU_NACK)->body.ack.type, TPU_CONFIGURE);
  EXPECT_EQ(h.b.cfg.pwm_hz, 100);
}

TEST(Board, TelemetryAt100HzReportsLastAppliedSeq) {
  Harness h;
  h.duties({0.2, 0, 0});
  const std::uint16_t seq = static_cast<std::uint16_t>(h.seq - 1);
  h.run_ms(100);
  EXPECT_EQ(h.count(TPU_TELEMETRY), 10);
  EXPECT_EQ(h.last(TPU_TELEMETRY)->body.telemetry.last_applied_seq, seq);
}

TEST(Board, CountsCrcErrors) {
  Harness h;
  std::vector<std::uint8_t> bad(std::begin(tpu_v_heartbeat), std::end(tpu_v_heartbeat));
  bad[3] ^= 0x01;
  for (auto byte : bad) tpu_board_rx_byte(&h.b, byte, h.now);
  h.run_ms(10);
  EXPECT_EQ(h.last(TPU_TELEMETRY)->body.telemetry.crc_errors, 1);
  EXPECT_EQ(h.b.armed, 0) << "a corrupt frame must not feed the watchdog";
}
