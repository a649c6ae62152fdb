// NAT_MODELDEF byte for byte per version (3.1, 4.0 with marker names, 4.1 with dataset sizes),
// the emulator's writer against the same bytes, datasets we walk but do not keep, and the
// parser against every truncation and against random garbage (error codes, never a crash).
#include <gtest/gtest.h>

#include <random>

#include "natnet_bytes.hpp"
#include "teleop/bridge/natnet_modeldef.hpp"
#include "teleop/bridge/natnet_parser.hpp"
#include "teleop/emulators/natnet_writer.hpp"

namespace bn = teleop::bridge::natnet;
using teleop::bridge::testing::Bytes;

namespace {

using teleop::bridge::testing::k31;
using teleop::bridge::testing::k40;
using teleop::bridge::testing::k41;

// Dataset type, then (4.1) its byte size, then its body.
void dataset(Bytes& p, bn::Version v, std::int32_t type, const Bytes& body) {
  p.i32(type);
  if (v.has_dataset_sizes()) p.i32(static_cast<std::int32_t>(body.size()));
  p.raw(body.b);
}

Bytes marker_set_body() {
  Bytes b;
  b.str("rig").i32(2).str("base_backbone").str("base_lateral");
  return b;
}

// Rigid body "seg" id 7, parent -1, offset, two markers: offsets, active labels, names (4.0+).
Bytes rigid_body_body(bn::Version v) {
  Bytes b;
  b.str("seg").i32(7).i32(-1).f32(0.1f).f32(0.2f).f32(0.3f);
  b.i32(2).f32(0).f32(0).f32(0).f32(0).f32(0.03f).f32(0);
  b.i32(0).i32(5);
  if (v.major >= 4) b.str("backbone").str("lateral");
  return b;
}

std::vector<std::uint8_t> payload(bn::Version v) {
  Bytes p;
  p.i32(2);
  dataset(p, v, bn::kMarkerSetDataset, marker_set_body());
  dataset(p, v, bn::kRigidBodyDataset, rigid_body_body(v));
  return p.b;
}

bn::ModelDefinitions expected() {
  bn::ModelDefinitions d;
  d.marker_sets.push_back({"rig", {"base_backbone", "base_lateral"}});
  bn::RigidBodyDescription rb;
  rb.name = "seg";
  rb.id = 7;
  rb.parent_id = -1;
  rb.offset = {0.1f, 0.2f, 0.3f};
  rb.markers = {{{0, 0, 0}, 0, "backbone"}, {{0, 0.03f, 0}, 5, "lateral"}};
  d.rigid_bodies.push_back(rb);
  return d;
}

}  // namespace

TEST(NatNetModelDef, SizesFollowTheVersion) {
  // 3.1 -> 4.0 adds the marker names (9 + 8 bytes); 4.1 adds a 4-byte size per dataset.
  EXPECT_EQ(payload(k31).size(), 4u + (4 + 35) + (4 + 60));  // count, marker set, rigid body
  EXPECT_EQ(payload(k40).size(), payload(k31).size() + 17);
  EXPECT_EQ(payload(k41).size(), payload(k40).size() + 8);
}

TEST(NatNetModelDef, ParsesHandBuiltBytesOfEachVersion) {
  for (bn::Version v : {k31, k40, k41}) {
    bn::ModelDefinitions d;
    ASSERT_EQ(bn::parse_model_definitions(payload(v), v, d), bn::ParseError::kOk) << bn::to_text(v);
    ASSERT_EQ(d.marker_sets.size(), 1u);
    EXPECT_EQ(d.marker_sets[0].name, "rig");
    EXPECT_EQ(d.marker_sets[0].marker_names[1], "base_lateral");
    const auto* rb = d.find_rigid_body("seg");
    ASSERT_NE(rb, nullptr);
    EXPECT_EQ(rb->id, 7);
    EXPECT_EQ(rb->parent_id, -1);
    EXPECT_FLOAT_EQ(rb->offset[2], 0.3f);
    ASSERT_EQ(rb->markers.size(), 2u);
    EXPECT_FLOAT_EQ(rb->markers[1].offset[1], 0.03f);
    EXPECT_EQ(rb->markers[1].active_label, 5);
    EXPECT_EQ(rb->markers[1].name, v.major >= 4 ? "lateral" : "");
    EXPECT_EQ(d.find_rigid_body("nope"), nullptr);
  }
}

TEST(NatNetModelDef, EmulatorWriterProducesTheHandBuiltBytes) {
  for (bn::Version v : {k31, k40, k41}) {
    auto defs = expected();
    if (v.major < 4)
      for (auto& m : defs.rigid_bodies[0].markers) m.name.clear();
    Bytes pkt;
    const auto body = payload(v);
    pkt.u16(bn::kModelDef).u16(static_cast<std::uint16_t>(body.size())).raw(body);
    EXPECT_EQ(teleop::emulators::write_model_def_packet(defs, v), pkt.b) << bn::to_text(v);
  }
}

TEST(NatNetModelDef, ReadWithAnotherVersionFailsInsteadOfMisreading) {
  bn::ModelDefinitions d;
  EXPECT_NE(bn::parse_model_definitions(payload(k41), k40, d), bn::ParseError::kOk);
  EXPECT_NE(bn::parse_model_definitions(payload(k40), k41, d), bn::ParseError::kOk);
}

TEST(NatNetModelDef, CamerasAreWalkedAndAssetsSkippedBySize) {
  Bytes camera;
  camera.str("cam 1").f32(1).f32(2).f32(3).f32(0).f32(0).f32(0).f32(1);
  Bytes asset;  // opaque to us: skipped by its size
  for (int i = 0; i < 12; ++i) asset.put(static_cast<std::uint8_t>(0xAB));
  Bytes p41;
  p41.i32(3);
  dataset(p41, k41, bn::kCameraDataset, camera);
  dataset(p41, k41, bn::kAssetDataset, asset);
  dataset(p41, k41, bn::kRigidBodyDataset, rigid_body_body(k41));
  bn::ModelDefinitions d;
  ASSERT_EQ(bn::parse_model_definitions(p41.b, k41, d), bn::ParseError::kOk);
  EXPECT_EQ(d.other_datasets, 2u);
  ASSERT_EQ(d.rigid_bodies.size(), 1u);
  // Before 4.1 nothing gives an unknown dataset's length: refuse rather than guess.
  Bytes p31;
  p31.i32(2);
  dataset(p31, k31, bn::kCameraDataset, camera);
  dataset(p31, k31, bn::kAssetDataset, asset);
  EXPECT_EQ(bn::parse_model_definitions(p31.b, k31, d), bn::ParseError::kUnknownDataset);
}

TEST(NatNetModelDef, WrongDatasetSizeIsReported) {
  auto p = payload(k41);
  const std::int32_t wrong = 3;
  std::memcpy(p.data() + 8, &wrong, 4);  // count(4) + type(4) -> the marker set's size
  bn::ModelDefinitions d;
  EXPECT_EQ(bn::parse_model_definitions(p, k41, d), bn::ParseError::kSectionSizeMismatch);
}

TEST(NatNetModelDef, UnsupportedVersionIsRefused) {
  bn::ModelDefinitions d;
  for (bn::Version v : {bn::Version{2, 9, 0, 0}, bn::Version{4, 2, 0, 0}, bn::Version{5, 0, 0, 0}})
    EXPECT_EQ(bn::parse_model_definitions(payload(k41), v, d), bn::ParseError::kUnsupportedVersion);
}

TEST(NatNetModelDef, EveryTruncationIsAnError) {
  for (bn::Version v : {k31, k40, k41}) {
    const auto p = payload(v);
    for (std::size_t n = 0; n < p.size(); ++n) {
      const std::vector<std::uint8_t> cut(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(n));
      bn::ModelDefinitions d;
      const auto e = bn::parse_model_definitions(cut, v, d);
      EXPECT_NE(e, bn::ParseError::kOk) << bn::to_text(v) << " length " << n;
      EXPECT_STRNE(bn::to_string(e), "?");
    }
  }
}

// Random bytes, and valid packets with random bytes overwritten: every outcome is a named code,
// and huge or negative counts are refused before anything is allocated for them.
TEST(NatNetModelDef, GarbageAndMutationsNeverCrash) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> byte(0, 255);
  std::size_t ok = 0, errors = 0;
  for (int i = 0; i < 20000; ++i) {
    const bn::Version v = i % 3 == 0 ? k31 : (i % 3 == 1 ? k40 : k41);
    std::vector<std::uint8_t> in;
    if (i % 2 == 0) {
      in.resize(static_cast<std::size_t>(rng() % 200));
      for (auto& b : in) b = static_cast<std::uint8_t>(byte(rng));
    } else {
      in = payload(v);
      for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k)
        in[rng() % in.size()] = static_cast<std::uint8_t>(byte(rng));
    }
    bn::ModelDefinitions d;
    const auto e = bn::parse_model_definitions(in, v, d);
    (e == bn::ParseError::kOk ? ok : errors) += 1;
    EXPECT_STRNE(bn::to_string(e), "?");
  }
  std::printf("modeldef garbage: %zu parsed, %zu refused with a code\n", ok, errors);
  EXPECT_GT(errors, 9000u);
  EXPECT_GT(ok, 0u) << "mutations inside names or floats must still parse";
}

TEST(NatNetResponse, CodeOrString) {
  bn::Response r;
  const std::uint8_t code[4] = {1, 0, 0, 0};
  ASSERT_EQ(bn::parse_response(code, r), bn::ParseError::kOk);
  EXPECT_TRUE(r.has_code);
  EXPECT_EQ(r.code, 1);
  Bytes s;
  s.str("Bitstream,4.1");
  ASSERT_EQ(bn::parse_response(s.b, r), bn::ParseError::kOk);
  EXPECT_FALSE(r.has_code);
  EXPECT_EQ(r.text, "Bitstream,4.1");
  const std::uint8_t unterminated[5] = {'a', 'b', 'c', 'd', 'e'};
  EXPECT_EQ(bn::parse_response(unterminated, r), bn::ParseError::kUnterminatedString);
}
