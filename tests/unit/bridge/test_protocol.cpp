// Pneumatic-unit protocol: test vectors, round trips, resynchronisation, error counting.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "teleop/bridge/protocol.hpp"
#include "tpu_crc16.h"
#include "tpu_vectors.h"

namespace tb = teleop::bridge;

namespace {

std::vector<tpu_message> feed(tb::Deframer& d, const std::uint8_t* bytes, std::size_t n) {
  std::vector<tpu_message> out;
  for (std::size_t i = 0; i < n; ++i) {
    tpu_message m;
    if (d.push(bytes[i], m).kind == tb::DeframeKind::kMessage) out.push_back(m);
  }
  return out;
}

template <std::size_t N>
tpu_message decode_one(const std::uint8_t (&v)[N]) {
  tb::Deframer d;
  auto msgs = feed(d, v, N);
  EXPECT_EQ(msgs.size(), 1u);
  return msgs.empty() ? tpu_message{} : msgs[0];
}

}  // namespace

TEST(Crc16, CcittFalseCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(tpu_crc16(reinterpret_cast<const std::uint8_t*>(s), 9), 0x29B1);
}

TEST(Cobs, RoundTripsRunsLongerThan254AndZeros) {
  std::vector<std::uint8_t> in(600);
  for (std::size_t i = 0; i < in.size(); ++i) in[i] = static_cast<std::uint8_t>(i % 300 == 7 ? 0 : 1 + i % 251);
  std::vector<std::uint8_t> enc(TPU_COBS_MAX_ENCODED(in.size()));
  const std::size_t n = tpu_cobs_encode(in.data(), in.size(), enc.data(), enc.size());
  ASSERT_GT(n, 0u);
  for (std::size_t i = 0; i < n; ++i) ASSERT_NE(enc[i], 0) << i;
  std::vector<std::uint8_t> dec(in.size());
  ASSERT_EQ(tpu_cobs_decode(enc.data(), n, dec.data(), dec.size()), static_cast<long>(in.size()));
  EXPECT_EQ(dec, in);
}

TEST(Cobs, RejectsCodeRunningPastEnd) {
  const std::uint8_t bad[] = {0x05, 0x11, 0x22};
  std::uint8_t out[8];
  EXPECT_EQ(tpu_cobs_decode(bad, sizeof(bad), out, sizeof(out)), -1);
}

TEST(ProtocolVectors, SetDutiesDecodesToDocumentedFields) {
  const tpu_message m = decode_one(tpu_v_set_duties_3);
  EXPECT_EQ(m.type, TPU_SET_DUTIES);
  EXPECT_EQ(m.seq, 0x0102);
  ASSERT_EQ(m.body.set_duties.count, 3);
  EXPECT_EQ(m.body.set_duties.duty[0], 2500);
  EXPECT_EQ(m.body.set_duties.duty[1], -10000);
  EXPECT_EQ(m.body.set_duties.duty[2], 0);
}

TEST(ProtocolVectors, EveryVectorReencodesByteForByte) {
  const tpu_vector vs[] = {
      {"set_duties_3", tpu_v_set_duties_3, sizeof(tpu_v_set_duties_3)},
      {"configure", tpu_v_configure, sizeof(tpu_v_configure)},
      {"heartbeat", tpu_v_heartbeat, sizeof(tpu_v_heartbeat)},
      {"vent_all", tpu_v_vent_all, sizeof(tpu_v_vent_all)},
      {"clear_fault", tpu_v_clear_fault, sizeof(tpu_v_clear_fault)},
      {"get_hello", tpu_v_get_hello, sizeof(tpu_v_get_hello)},
      {"hello", tpu_v_hello, sizeof(tpu_v_hello)},
      {"ack", tpu_v_ack, sizeof(tpu_v_ack)},
      {"nack", tpu_v_nack, sizeof(tpu_v_nack)},
      {"telemetry_2", tpu_v_telemetry_2, sizeof(tpu_v_telemetry_2)},
  };
  for (const auto& v : vs) {
    tb::Deframer d;
    auto msgs = feed(d, v.wire, v.len);
    ASSERT_EQ(msgs.size(), 1u) << v.name;
    tb::WireBuffer buf;
    const auto wire = tb::encode(msgs[0], buf);
    ASSERT_EQ(wire.size(), v.len) << v.name;
    EXPECT_TRUE(std::equal(wire.begin(), wire.end(), v.wire)) << v.name;
  }
}

TEST(ProtocolVectors, TelemetryAndAckFields) {
  const tpu_message t = decode_one(tpu_v_telemetry_2);
  EXPECT_EQ(t.body.telemetry.board_ms, 123456u);
  EXPECT_EQ(t.body.telemetry.fault_bits, TPU_FAULT_HOST_SILENT);
  EXPECT_EQ(t.body.telemetry.duty[1], -1200);
  EXPECT_EQ(t.body.telemetry.pressure[3], 650);
  const tpu_message n = decode_one(tpu_v_nack);
  EXPECT_EQ(n.body.ack.seq, 8);
  EXPECT_EQ(n.body.ack.type, TPU_SET_DUTIES);
  EXPECT_EQ(n.body.ack.reason, TPU_NACK_FAULT_LATCHED);
}

TEST(Protocol, RandomMessagesRoundTrip) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> duty(-TPU_DUTY_FULL, TPU_DUTY_FULL);
  for (int k = 0; k < 500; ++k) {
    tpu_message m = tb::make_message(k % 2 ? TPU_SET_DUTIES : TPU_TELEMETRY, static_cast<std::uint16_t>(rng()));
    const std::uint8_t count = static_cast<std::uint8_t>(1 + rng() % TPU_MAX_SEGMENTS);
    if (m.type == TPU_SET_DUTIES) {
      m.body.set_duties.count = count;
      for (int i = 0; i < count; ++i) m.body.set_duties.duty[i] = static_cast<std::int16_t>(duty(rng));
    } else {
      m.body.telemetry.count = count;
      m.body.telemetry.board_ms = static_cast<std::uint32_t>(rng());
      for (int i = 0; i < count; ++i) m.body.telemetry.duty[i] = static_cast<std::int16_t>(duty(rng));
      for (int i = 0; i < 2 * count; ++i) m.body.telemetry.pressure[i] = static_cast<std::uint16_t>(rng());
    }
    tb::WireBuffer buf;
    const auto wire = tb::encode(m, buf);
    ASSERT_FALSE(wire.empty());
    tb::Deframer d;
    auto msgs = feed(d, wire.data(), wire.size());
    ASSERT_EQ(msgs.size(), 1u);
    EXPECT_EQ(std::memcmp(&msgs[0], &m, sizeof(m)), 0);
  }
}

TEST(Protocol, EncodeRejectsOutOfRangeDuty) {
  tpu_message m = tb::make_message(TPU_SET_DUTIES, 1);
  m.body.set_duties.count = 1;
  m.body.set_duties.duty[0] = TPU_DUTY_FULL + 1;
  tb::WireBuffer buf;
  EXPECT_TRUE(tb::encode(m, buf).empty());
}

TEST(Deframer, ResynchronisesAfterGarbage) {
  // Garbage without a trailing 0x00 runs into the next frame and costs that one frame
  // (its CRC fails); the frame after it is received. A delimiter after the garbage (the host
  // sends one 0x00 after opening the port) saves even the first frame.
  std::mt19937 rng(7);
  for (bool delimiter_after_garbage : {false, true}) {
    std::vector<std::uint8_t> stream;
    for (int i = 0; i < 300; ++i) stream.push_back(static_cast<std::uint8_t>(rng()));  // incl. zeros
    for (int i = 0; i < 20; ++i) stream.push_back(static_cast<std::uint8_t>(1 + rng() % 255));
    if (delimiter_after_garbage) stream.push_back(0x00);
    stream.insert(stream.end(), std::begin(tpu_v_set_duties_3), std::end(tpu_v_set_duties_3));
    stream.insert(stream.end(), std::begin(tpu_v_heartbeat), std::end(tpu_v_heartbeat));
    tb::Deframer d;
    auto msgs = feed(d, stream.data(), stream.size());
    ASSERT_GE(msgs.size(), 1u);
    EXPECT_EQ(msgs.back().type, TPU_HEARTBEAT);
    if (delimiter_after_garbage) {
      ASSERT_GE(msgs.size(), 2u);
      EXPECT_EQ(msgs[msgs.size() - 2].type, TPU_SET_DUTIES);
    }
    EXPECT_GT(d.crc_errors() + d.framing_errors(), 0u);
  }
}

TEST(Deframer, OverlongFrameIsDroppedAndCounted) {
  std::vector<std::uint8_t> stream(TPU_MAX_WIRE + 40, 0x11);
  stream.push_back(0x00);
  stream.insert(stream.end(), std::begin(tpu_v_vent_all), std::end(tpu_v_vent_all));
  tb::Deframer d;
  auto msgs = feed(d, stream.data(), stream.size());
  ASSERT_EQ(msgs.size(), 1u);
  EXPECT_EQ(msgs[0].type, TPU_VENT_ALL);
  EXPECT_EQ(d.framing_errors(), 1u);
}

TEST(Deframer, CorruptedBytesAreCountedAsCrcErrors) {
  // The heartbeat vector is one COBS block (07 | 6 data bytes | 00): flipping a data bit
  // keeps the framing and must fail the CRC.
  tb::Deframer d;
  for (std::size_t at = 1; at <= 6; ++at) {
    std::vector<std::uint8_t> f(std::begin(tpu_v_heartbeat), std::end(tpu_v_heartbeat));
    f[at] ^= 0x40;
    EXPECT_TRUE(feed(d, f.data(), f.size()).empty()) << at;
  }
  EXPECT_EQ(d.crc_errors(), 6u);
  EXPECT_EQ(d.frames_ok(), 0u);
  EXPECT_EQ(feed(d, tpu_v_heartbeat, sizeof(tpu_v_heartbeat)).size(), 1u);
}

TEST(Deframer, WrongVersionIsAParseErrorNotAMessage) {
  tpu_message m = tb::make_message(TPU_HEARTBEAT, 3);
  m.version = 2;
  tb::WireBuffer buf;
  const auto wire = tb::encode(m, buf);
  tb::Deframer d;
  tpu_message out;
  tb::DeframeResult last{};
  for (auto b : wire) last = d.push(b, out);
  EXPECT_EQ(last.kind, tb::DeframeKind::kDropped);
  EXPECT_EQ(last.status, TPU_ERR_VERSION);
}

TEST(DutyConversion, ClampsAndRoundsAndMapsNanToZero) {
  EXPECT_EQ(tb::duty_to_wire(0.25), 2500);
  EXPECT_EQ(tb::duty_to_wire(-2.0), -TPU_DUTY_FULL);
  EXPECT_EQ(tb::duty_to_wire(std::nan("")), 0);
  EXPECT_DOUBLE_EQ(tb::duty_from_wire(-5000), -0.5);
}
