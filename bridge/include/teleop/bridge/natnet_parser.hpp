// Bounds-checked NatNet packet parsers: every read is checked against the datagram's end,
// counts are checked against the bytes left, nothing allocates, errors come back as codes.
// This is the code the libFuzzer target drives (tests/fuzz/bridge).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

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

// FRAMEOFDATA payload for NatNet 3.0, 3.1 and 4.x (4.1+ with section sizes).
[[nodiscard]] ParseError parse_frame(std::span<const std::uint8_t> payload, Version version,
                                     FrameOfData& out) noexcept;

}  // namespace teleop::bridge::natnet
