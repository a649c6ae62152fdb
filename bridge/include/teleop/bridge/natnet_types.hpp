// NatNet (OptiTrack Motive) wire vocabulary: message ids, versions, and the fixed-capacity
// records a parsed frame fills. Layouts: /work/shared/HARDWARE.md and docs/bridge.md; which
// version has which layout: natnet_version.hpp.
#pragma once

#include <array>
#include <cstdint>

#include "teleop/bridge/natnet_version.hpp"

namespace teleop::bridge::natnet {

enum MessageId : std::uint16_t {
  kConnect = 0,
  kServerInfo = 1,
  kRequest = 2,
  kResponse = 3,
  kRequestModelDef = 4,
  kModelDef = 5,
  kRequestFrameOfData = 6,
  kFrameOfData = 7,
  kMessageString = 8,
  kDisconnect = 9,
  kKeepAlive = 10,
  kUnrecognizedRequest = 100,
};

inline constexpr std::uint16_t kCommandPort = 1510;
inline constexpr std::uint16_t kDataPort = 1511;
inline constexpr const char* kDefaultMulticastGroup = "239.255.42.99";
inline constexpr std::size_t kHeaderBytes = 4;          // uint16 id, uint16 payload bytes
inline constexpr std::size_t kServerInfoBytes = 279;    // 256 + 4 + 4 + 8 + 2 + 1 + 4
inline constexpr std::size_t kRigidBodyBytes = 38;      // 3.0+
inline constexpr std::size_t kLabeledMarkerBytes = 26;  // 3.0+: id, xyz, size, params, residual

enum class ParseError : std::uint8_t {
  kOk,
  kTruncated,            // the packet ends inside a field
  kBadHeader,            // payload length disagrees with the datagram
  kWrongMessage,         // not the message this parser reads
  kBadCount,             // negative count, or more items than bytes left could hold
  kSectionSizeMismatch,  // 4.1+: a section's declared size disagrees with its content
  kUnsupportedVersion,   // not one of kSupportedVersions
  kUnterminatedString,
  kUnknownDataset,  // MODELDEF: a dataset type that cannot be walked without a size (before 4.1)
};

[[nodiscard]] const char* to_string(ParseError e) noexcept;

struct RigidBody {
  std::int32_t id{0};
  std::array<float, 3> position{};     // m
  std::array<float, 4> orientation{};  // qx, qy, qz, qw
  float mean_error{0};
  bool tracked{false};  // params bit 0
};

struct LabeledMarker {
  std::int32_t id{0};  // high 16 bits model id, low 16 marker id
  std::array<float, 3> position{};
  float size{0};
  std::uint16_t params{0};
  bool occluded{false};  // params bit 0
  float residual{0};
  [[nodiscard]] std::uint16_t model_id() const noexcept {
    return static_cast<std::uint16_t>(static_cast<std::uint32_t>(id) >> 16);
  }
  [[nodiscard]] std::uint16_t marker_id() const noexcept { return static_cast<std::uint16_t>(id & 0xFFFF); }
};

inline constexpr std::size_t kMaxRigidBodies = 32;
inline constexpr std::size_t kMaxLabeledMarkers = 128;

// One FRAMEOFDATA, parsed without allocation. Items beyond capacity are counted, not stored.
struct FrameOfData {
  std::int32_t frame_number{0};
  std::array<RigidBody, kMaxRigidBodies> rigid_bodies{};
  std::uint16_t rigid_body_count{0};
  std::uint16_t rigid_bodies_dropped{0};
  std::array<LabeledMarker, kMaxLabeledMarkers> labeled_markers{};
  std::uint16_t labeled_marker_count{0};
  std::uint16_t labeled_markers_dropped{0};
  std::uint32_t timecode{0};
  std::uint32_t timecode_subframe{0};
  double timestamp_s{0};
  std::uint64_t camera_mid_exposure_ticks{0};
  std::uint64_t camera_data_received_ticks{0};
  std::uint64_t transmit_ticks{0};
  std::uint32_t precision_timestamp_s{0};         // 4.1+
  std::uint32_t precision_timestamp_fraction{0};  // 4.1+
  std::int16_t params{0};

  [[nodiscard]] const RigidBody* find_rigid_body(std::int32_t rb_id) const noexcept {
    for (std::uint16_t i = 0; i < rigid_body_count; ++i)
      if (rigid_bodies[i].id == rb_id) return &rigid_bodies[i];
    return nullptr;
  }
  [[nodiscard]] const LabeledMarker* find_marker(std::int32_t marker_id) const noexcept {
    for (std::uint16_t i = 0; i < labeled_marker_count; ++i)
      if (labeled_markers[i].id == marker_id) return &labeled_markers[i];
    return nullptr;
  }
};

struct ServerInfo {
  std::array<char, 256> app_name{};
  std::array<std::uint8_t, 4> app_version{};
  Version natnet{};
  std::uint64_t clock_frequency_hz{0};  // high-resolution tick rate of the frame timestamps
  std::uint16_t data_port{0};
  bool multicast{false};
  std::array<std::uint8_t, 4> multicast_group{};
};

}  // namespace teleop::bridge::natnet
