// Bounds-checked NatNet packet parsers: every read is checked against the datagram's end,
// counts are checked against the bytes left, nothing allocates, errors come back as codes.
// This is the code the libFuzzer target drives (tests/fuzz/bridge).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "teleop/bridge/natnet_types.hpp"

namespace teleop::bridge::natnet {

struct PacketView {
  std::uint16_t message_id{0};
  std::span<const std::uint8_t> payload;
};

// Splits a datagram into id and payload; the declared size must fit in the datagram.
[[nodiscard]] ParseError parse_packet(std::span<const std::uint8_t> datagram, PacketView& out) noexcept;

// SERVERINFO payload (279 bytes; older servers send 264 without the clock/port tail).
[[nodiscard]] ParseError parse_server_info(std::span<const std::uint8_t> payload, ServerInfo& out) noexcept;

// FRAMEOFDATA payload for the versions of kSupportedVersions (4.1 with section sizes);
// any other version is kUnsupportedVersion.
[[nodiscard]] ParseError parse_frame(std::span<const std::uint8_t> payload, Version version, FrameOfData& out) noexcept;

// NAT_RESPONSE payload: Motive answers a command with a 4-byte int32 code (0 = done) or
// with a NUL-terminated string (e.g. "Bitstream,4.1" for the query "Bitstream").
struct Response {
  bool has_code{false};
  std::int32_t code{0};
  std::string_view text;  // views the payload
};
[[nodiscard]] ParseError parse_response(std::span<const std::uint8_t> payload, Response& out) noexcept;

}  // namespace teleop::bridge::natnet
