// NatNet parsing of hand-built 3.0, 3.1, 4.0 and 4.1 packets, byte for byte, plus the emulator's
// writer against the same bytes, section skipping, malformed input, and the supported-version
// list (anything else refused).
#include <gtest/gtest.h>

#include <stdexcept>

#include "natnet_bytes.hpp"
#include "teleop/bridge/natnet_parser.hpp"
#include "teleop/emulators/natnet_commands.hpp"
#include "teleop/emulators/natnet_writer.hpp"

namespace bn = teleop::bridge::natnet;
using teleop::bridge::testing::Bytes;

namespace {

using teleop::bridge::testing::k30;
using teleop::bridge::testing::k31;
using teleop::bridge::testing::k40;
using teleop::bridge::testing::k41;

void rigid_body(Bytes& p) {
  p.i32(7).f32(0.1f).f32(0.2f).f32(0.3f);     // id, position
  p.f32(0.0f).f32(0.0f).f32(0.6f).f32(0.8f);  // qx qy qz qw
  p.f32(0.0005f).i16(1);                      // mean error, params: tracked
}

void suffix(Bytes& p, bool v41) {
  p.u32(0x01020304).u32(5).f64(12.5);        // timecode, subframe, timestamp
  p.u64(1000000).u64(1000100).u64(1000200);  // mid-exposure, received, transmit
  if (v41) p.u32(1700000000).u32(123456);    // precision timestamp
  p.i16(0).i32(0);                           // params, end of data
}

// One rigid body and nothing else (HARDWARE.md: 116 payload bytes in 3.1, 160 in 4.1).
std::vector<std::uint8_t> one_rigid_body_payload(bool v41) {
  Bytes p;
  auto count = [&](std::int32_t n, std::int32_t bytes) {
    p.i32(n);
    if (v41) p.i32(bytes);
  };
  p.i32(42);     // frame number
  count(0, 0);   // marker sets
  count(0, 0);   // legacy unlabeled markers
  count(1, 38);  // rigid bodies
  rigid_body(p);
  count(0, 0);           // skeletons
  if (v41) count(0, 0);  // assets
  count(0, 0);           // labeled markers
  count(0, 0);           // force plates
  count(0, 0);           // devices
  suffix(p, v41);
  return p.b;
}

std::vector<std::uint8_t> packet(std::uint16_t id, const std::vector<std::uint8_t>& payload) {
  Bytes b;
  b.u16(id).u16(static_cast<std::uint16_t>(payload.size())).raw(payload);
  return b.b;
}

void expect_one_rigid_body(const bn::FrameOfData& f, bool v41) {
  EXPECT_EQ(f.frame_number, 42);
  ASSERT_EQ(f.rigid_body_count, 1);
  const auto& rb = f.rigid_bodies[0];
  EXPECT_EQ(rb.id, 7);
  EXPECT_FLOAT_EQ(rb.position[2], 0.3f);
  EXPECT_FLOAT_EQ(rb.orientation[2], 0.6f);
  EXPECT_FLOAT_EQ(rb.orientation[3], 0.8f);
  EXPECT_TRUE(rb.tracked);
  EXPECT_EQ(f.labeled_marker_count, 0);
  EXPECT_EQ(f.timecode, 0x01020304u);
  EXPECT_DOUBLE_EQ(f.timestamp_s, 12.5);
  EXPECT_EQ(f.camera_mid_exposure_ticks, 1000000u);
  EXPECT_EQ(f.transmit_ticks, 1000200u);
  EXPECT_EQ(f.precision_timestamp_fraction, v41 ? 123456u : 0u);
}

// The frame one_rigid_body_payload() encodes (without the 4.1 precision timestamp).
bn::FrameOfData one_rigid_body_frame() {
  bn::FrameOfData f;
  f.frame_number = 42;
  f.rigid_body_count = 1;
  f.rigid_bodies[0] = {7, {0.1f, 0.2f, 0.3f}, {0.0f, 0.0f, 0.6f, 0.8f}, 0.0005f, true};
  f.timecode = 0x01020304;
  f.timecode_subframe = 5;
  f.timestamp_s = 12.5;
  f.camera_mid_exposure_ticks = 1000000;
  f.camera_data_received_ticks = 1000100;
  f.transmit_ticks = 1000200;
  return f;
}

// A 4.1 frame with content in every section the client skips.
std::vector<std::uint8_t> busy_payload(bool v41) {
  Bytes p;
  p.i32(9);
  // marker sets: one named set with two markers
  {
    Bytes s;
    s.str("rig").i32(2).f32(1).f32(2).f32(3).f32(4).f32(5).f32(6);
    p.i32(1);
    if (v41) p.i32(static_cast<std::int32_t>(s.size()));
    p.raw(s.b);
  }
  // legacy unlabeled: one marker
  p.i32(1);
  if (v41) p.i32(12);
  p.f32(9).f32(9).f32(9);
  // rigid bodies: two
  p.i32(2);
  if (v41) p.i32(76);
  rigid_body(p);
  rigid_body(p);
  // skeletons: one with one bone
  {
    Bytes s;
    s.i32(3).i32(1);
    rigid_body(s);
    p.i32(1);
    if (v41) p.i32(static_cast<std::int32_t>(s.size()));
    p.raw(s.b);
  }
  if (v41) {  // assets: opaque to us, skipped by size
    p.i32(1).i32(10);
    for (int i = 0; i < 10; ++i) p.put(static_cast<std::uint8_t>(0xEE));
  }
  // labeled markers: two, the second occluded
  p.i32(2);
  if (v41) p.i32(52);
  p.i32((1 << 16) | 3).f32(0.5f).f32(0.6f).f32(0.7f).f32(0.012f).u16(0x0004).f32(0.0001f);
  p.i32((1 << 16) | 4).f32(0.8f).f32(0.9f).f32(1.0f).f32(0.012f).u16(0x0001).f32(0.0f);
  // force plates: none; devices: one with two channels of 1 and 3 samples
  p.i32(0);
  if (v41) p.i32(0);
  {
    Bytes s;
    s.i32(11).i32(2).i32(1).f32(1).i32(3).f32(1).f32(2).f32(3);
    p.i32(1);
    if (v41) p.i32(static_cast<std::int32_t>(s.size()));
    p.raw(s.b);
  }
  suffix(p, v41);
  return p.b;
}

}  // namespace

TEST(NatNetFrame, OneRigidBodyIs116BytesIn31And160In41) {
  EXPECT_EQ(one_rigid_body_payload(false).size(), 116u);
  EXPECT_EQ(one_rigid_body_payload(true).size(), 160u);
}

TEST(NatNetFrame, ParsesHandBuilt31PacketFieldByField) {
  const auto pkt = packet(bn::kFrameOfData, one_rigid_body_payload(false));
  bn::PacketView pv;
  ASSERT_EQ(bn::parse_packet(pkt, pv), bn::ParseError::kOk);
  EXPECT_EQ(pv.message_id, bn::kFrameOfData);
  EXPECT_EQ(pv.payload.size(), 116u);
  bn::FrameOfData f;
  ASSERT_EQ(bn::parse_frame(pv.payload, k31, f), bn::ParseError::kOk);
  expect_one_rigid_body(f, false);
  // 3.0 has the same layout as 3.1 for this content.
  ASSERT_EQ(bn::parse_frame(pv.payload, k30, f), bn::ParseError::kOk);
  expect_one_rigid_body(f, false);
}

TEST(NatNetFrame, ParsesHandBuilt41PacketFieldByField) {
  const auto pkt = packet(bn::kFrameOfData, one_rigid_body_payload(true));
  bn::PacketView pv;
  ASSERT_EQ(bn::parse_packet(pkt, pv), bn::ParseError::kOk);
  bn::FrameOfData f;
  ASSERT_EQ(bn::parse_frame(pv.payload, k41, f), bn::ParseError::kOk);
  expect_one_rigid_body(f, true);
  // Read with the wrong version the sizes are taken for content: it must fail, not misread.
  EXPECT_NE(bn::parse_frame(pv.payload, k31, f), bn::ParseError::kOk);
}

TEST(NatNetFrame, EmulatorWriterProducesTheHandBuiltBytes) {
  for (bool v41 : {false, true}) {
    bn::FrameOfData f = one_rigid_body_frame();
    if (v41) {
      f.precision_timestamp_s = 1700000000;
      f.precision_timestamp_fraction = 123456;
    }
    const auto written = teleop::emulators::write_frame_packet(f, v41 ? k41 : k31);
    EXPECT_EQ(written, packet(bn::kFrameOfData, one_rigid_body_payload(v41))) << (v41 ? "4.1" : "3.1");
  }
}

TEST(NatNetFrame, SkipsUnusedSectionsAndReadsLabeledMarkers) {
  for (bool v41 : {false, true}) {
    const auto payload = busy_payload(v41);
    bn::FrameOfData f;
    ASSERT_EQ(bn::parse_frame(payload, v41 ? k41 : k31, f), bn::ParseError::kOk) << v41;
    EXPECT_EQ(f.frame_number, 9);
    EXPECT_EQ(f.rigid_body_count, 2);
    ASSERT_EQ(f.labeled_marker_count, 2);
    EXPECT_EQ(f.labeled_markers[0].model_id(), 1);
    EXPECT_EQ(f.labeled_markers[0].marker_id(), 3);
    EXPECT_FLOAT_EQ(f.labeled_markers[0].position[1], 0.6f);
    EXPECT_FALSE(f.labeled_markers[0].occluded);
    EXPECT_TRUE(f.labeled_markers[1].occluded);
    EXPECT_EQ(f.camera_mid_exposure_ticks, 1000000u);
  }
}

TEST(NatNetFrame, EveryTruncationIsAnErrorNeverARead) {
  for (bool v41 : {false, true}) {
    const auto payload = busy_payload(v41);
    for (std::size_t n = 0; n < payload.size(); ++n) {
      std::vector<std::uint8_t> cut(payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n));
      bn::FrameOfData f;
      EXPECT_NE(bn::parse_frame(cut, v41 ? k41 : k31, f), bn::ParseError::kOk) << "length " << n;
    }
  }
}

TEST(NatNetFrame, WrongSectionSizeIsReported) {
  auto payload = one_rigid_body_payload(true);
  // rigid body section size sits after frame(4) + 2 x (count, size)(16) + count(4)
  const std::int32_t wrong = 30;
  std::memcpy(payload.data() + 24, &wrong, 4);
  bn::FrameOfData f;
  EXPECT_EQ(bn::parse_frame(payload, k41, f), bn::ParseError::kSectionSizeMismatch);
}

TEST(NatNetFrame, AbsurdCountsAreRejected) {
  auto payload = one_rigid_body_payload(false);
  const std::int32_t huge = 0x7FFFFFFF, negative = -1;
  std::memcpy(payload.data() + 12, &huge, 4);  // rigid body count
  bn::FrameOfData f;
  EXPECT_EQ(bn::parse_frame(payload, k31, f), bn::ParseError::kBadCount);
  std::memcpy(payload.data() + 12, &negative, 4);
  EXPECT_EQ(bn::parse_frame(payload, k31, f), bn::ParseError::kBadCount);
}

TEST(NatNetFrame, VersionsOutsideTheListAreUnsupported) {
  bn::FrameOfData f;
  for (bn::Version v : {bn::Version{2, 10, 0, 0}, bn::Version{3, 2, 0, 0}, bn::Version{4, 2, 0, 0},
                        bn::Version{5, 0, 0, 0}, bn::Version{0, 0, 0, 0}})
    EXPECT_EQ(bn::parse_frame(one_rigid_body_payload(false), v, f), bn::ParseError::kUnsupportedVersion)
        << bn::to_text(v);
}

// OptiTrack's PacketClient reads section sizes, assets and the precision timestamp from 4.1 on
// only, so Motive's 4.0 frame is the 3.x frame: 116 bytes, not 160 (nor 124 with the timestamp).
TEST(NatNetFrame, Frame40IsWrittenAndReadAs3x) {
  const auto p30 = one_rigid_body_payload(false);
  bn::FrameOfData f;
  ASSERT_EQ(bn::parse_frame(p30, k40, f), bn::ParseError::kOk);
  expect_one_rigid_body(f, false);
  EXPECT_NE(bn::parse_frame(one_rigid_body_payload(true), k40, f), bn::ParseError::kOk);
  bn::FrameOfData w = one_rigid_body_frame();
  w.precision_timestamp_s = 99;  // not on the wire before 4.1
  for (bn::Version v : {k30, k31, k40})
    EXPECT_EQ(teleop::emulators::write_frame_packet(w, v), packet(bn::kFrameOfData, p30)) << bn::to_text(v);
}

TEST(NatNetVersion, TheListIsExactlyWhatTheLayoutsCover) {
  EXPECT_STREQ(bn::kSupportedVersionsText, "3.0, 3.1, 4.0, 4.1");
  for (const auto& v : bn::kSupportedVersions) EXPECT_TRUE(bn::is_supported(v));
  EXPECT_FALSE(bn::is_supported({4, 2, 0, 0}));
  EXPECT_FALSE(bn::is_supported({2, 9, 0, 0}));
  EXPECT_TRUE(bn::is_supported({4, 1, 3, 7})) << "build and revision do not change the layout";
  EXPECT_TRUE(k41.has_section_sizes());
  EXPECT_FALSE(k40.has_section_sizes());
  EXPECT_TRUE(k40.has_rigid_body_marker_names());
  EXPECT_FALSE(k31.has_rigid_body_marker_names());
  EXPECT_TRUE(k40.can_switch_bitstream());
  EXPECT_FALSE(k31.can_switch_bitstream());
}

TEST(NatNetVersion, ParsesSupportedAndRefusesTheRestNamingTheField) {
  EXPECT_EQ(bn::parse_supported_version("4.0", "--natnet-version"), k40);
  EXPECT_EQ(bn::parse_supported_version("3.1", "x"), k31);
  for (const char* bad : {"4.2", "2.9", "5.0", "3", "4.", ".1", "4.1.0", "a.b", "", "4,1", "300.1"}) {
    try {
      (void)bn::parse_supported_version(bad, "natnet.bitstream");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("natnet.bitstream: ", 0), 0u) << what;
      EXPECT_NE(what.find("supported: 3.0, 3.1, 4.0, 4.1"), std::string::npos) << what;
    }
  }
  EXPECT_NO_THROW(bn::require_supported({0, 0, 0, 0}, "f", true));
  EXPECT_THROW(bn::require_supported({0, 0, 0, 0}, "f", false), std::invalid_argument);
}

TEST(NatNetFrame, RigidBodiesBeyondCapacityAreCountedNotStored) {
  Bytes p;
  p.i32(1).i32(0).i32(0).i32(static_cast<std::int32_t>(bn::kMaxRigidBodies + 3));
  for (std::size_t i = 0; i < bn::kMaxRigidBodies + 3; ++i) rigid_body(p);
  p.i32(0).i32(0).i32(0).i32(0);
  suffix(p, false);
  bn::FrameOfData f;
  ASSERT_EQ(bn::parse_frame(p.b, k31, f), bn::ParseError::kOk);
  EXPECT_EQ(f.rigid_body_count, bn::kMaxRigidBodies);
  EXPECT_EQ(f.rigid_bodies_dropped, 3);
}

TEST(NatNetPacket, DeclaredSizeMustFitTheDatagram) {
  auto pkt = packet(bn::kFrameOfData, one_rigid_body_payload(false));
  pkt.pop_back();
  bn::PacketView pv;
  EXPECT_EQ(bn::parse_packet(pkt, pv), bn::ParseError::kBadHeader);
  EXPECT_EQ(bn::parse_packet(std::span<const std::uint8_t>(pkt.data(), 3), pv), bn::ParseError::kTruncated);
}

TEST(NatNetServerInfo, Parses279BytePayload) {
  const std::uint8_t group[4] = {239, 255, 42, 99};
  const auto pkt = teleop::emulators::write_server_info_packet("Motive", k41, 10000000, 1511, true, group);
  ASSERT_GE(pkt.size(), 4u);
  std::uint16_t declared = 0;
  std::memcpy(&declared, pkt.data() + 2, 2);
  EXPECT_EQ(declared, 279u);
  ASSERT_EQ(pkt.size(), 4u + 279u);
  // Hand check of the tail: clock frequency right after the two version quads.
  std::uint64_t hz = 0;
  std::memcpy(&hz, pkt.data() + 4 + 264, 8);
  EXPECT_EQ(hz, 10000000u);
  bn::PacketView pv;
  ASSERT_EQ(bn::parse_packet(pkt, pv), bn::ParseError::kOk);
  bn::ServerInfo info;
  ASSERT_EQ(bn::parse_server_info(pv.payload, info), bn::ParseError::kOk);
  EXPECT_STREQ(info.app_name.data(), "Motive");
  EXPECT_EQ(info.natnet, k41);
  EXPECT_EQ(info.clock_frequency_hz, 10000000u);
  EXPECT_EQ(info.data_port, 1511);
  EXPECT_TRUE(info.multicast);
  EXPECT_EQ(info.multicast_group[3], 99);
  EXPECT_NE(bn::parse_server_info(pv.payload.first(100), info), bn::ParseError::kOk);
}

namespace {

std::int32_t response_code(const std::vector<std::uint8_t>& pkt) {
  bn::PacketView pv;
  EXPECT_EQ(bn::parse_packet(pkt, pv), bn::ParseError::kOk);
  EXPECT_EQ(pv.message_id, bn::kResponse);
  bn::Response r;
  EXPECT_EQ(bn::parse_response(pv.payload, r), bn::ParseError::kOk);
  EXPECT_TRUE(r.has_code);
  return r.code;
}

}  // namespace

TEST(NatNetCommands, BitstreamSwitchesToASupportedVersion) {
  namespace em = teleop::emulators;
  const auto a = em::answer_command("Bitstream,3.1", k41, k41, false);
  EXPECT_EQ(response_code(a.packet), em::kCommandDone);
  EXPECT_EQ(a.stream, k31);
  const auto q = em::answer_command("Bitstream", k40, k40, false);  // the query: "Bitstream,M.m"
  bn::PacketView pv;
  ASSERT_EQ(bn::parse_packet(q.packet, pv), bn::ParseError::kOk);
  bn::Response r;
  ASSERT_EQ(bn::parse_response(pv.payload, r), bn::ParseError::kOk);
  EXPECT_EQ(r.text, "Bitstream,4.0");
}

TEST(NatNetCommands, RefusalsAreAnsweredAndLeaveTheStreamAlone) {
  namespace em = teleop::emulators;
  for (const char* bad : {"Bitstream,4.2", "Bitstream,2.9", "Bitstream,x"}) {
    const auto a = em::answer_command(bad, k41, k41, false);
    EXPECT_EQ(response_code(a.packet), em::kCommandFailed) << bad;
    EXPECT_EQ(a.stream, k41);
    EXPECT_NE(a.log.find("supported: 3.0, 3.1, 4.0, 4.1"), std::string::npos) << a.log;
  }
  EXPECT_EQ(response_code(em::answer_command("Bitstream,3.1", k41, k41, true).packet), em::kCommandFailed);
  // A 3.x server is Motive 2.x: it does not know the command.
  const auto old = em::answer_command("Bitstream,4.1", k31, k31, false);
  // ... while a 4.1 server switched to 3.1 still can switch back.
  EXPECT_EQ(response_code(em::answer_command("Bitstream,4.1", k41, k31, false).packet), em::kCommandDone);
  EXPECT_EQ(old.stream, k31);
  bn::PacketView pv;
  ASSERT_EQ(bn::parse_packet(old.packet, pv), bn::ParseError::kOk);
  EXPECT_EQ(pv.message_id, bn::kUnrecognizedRequest);
  ASSERT_EQ(bn::parse_packet(em::answer_command("MakeCoffee", k41, k41, false).packet, pv), bn::ParseError::kOk);
  EXPECT_EQ(pv.message_id, bn::kUnrecognizedRequest);
  EXPECT_EQ(response_code(em::answer_command("TimelinePlay", k41, k41, false).packet), em::kCommandDone);
}
