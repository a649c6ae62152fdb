// Serialises NatNet packets the way Motive does (3.0, 3.1, 4.x with 4.1 section sizes), for
// the emulated server. Written independently of bridge's parser; the tests cross-check
// the two and separately check hand-built packets byte for byte.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "teleop/bridge/natnet_types.hpp"

namespace teleop::sim::emulators {

[[nodiscard]] std::vector<std::uint8_t> write_frame_packet(const bridge::natnet::FrameOfData& f,
                                                           bridge::natnet::Version v);
[[nodiscard]] std::vector<std::uint8_t> write_server_info_packet(const std::string& app_name,
                                                                 bridge::natnet::Version v,
                                                                 std::uint64_t clock_hz, std::uint16_t data_port,
                                                                 bool multicast, const std::uint8_t group[4]);

}  // namespace teleop::sim::emulators
