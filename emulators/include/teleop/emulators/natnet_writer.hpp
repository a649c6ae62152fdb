// Serialises NatNet packets the way Motive does for each supported version (3.0, 3.1, 4.0,
// 4.1: natnet_version.hpp), for the emulated server. Written independently of bridge's parser; the tests cross-check
// the two and separately check hand-built packets byte for byte.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "teleop/bridge/natnet_modeldef.hpp"
#include "teleop/bridge/natnet_types.hpp"

namespace teleop::emulators {

[[nodiscard]] std::vector<std::uint8_t> write_frame_packet(const bridge::natnet::FrameOfData& f,
                                                           bridge::natnet::Version v);
[[nodiscard]] std::vector<std::uint8_t> write_server_info_packet(const std::string& app_name, bridge::natnet::Version v,
                                                                 std::uint64_t clock_hz, std::uint16_t data_port,
                                                                 bool multicast, const std::uint8_t group[4]);
// NAT_MODELDEF with the marker sets, then the rigid bodies (the order Motive lists them in).
[[nodiscard]] std::vector<std::uint8_t> write_model_def_packet(const bridge::natnet::ModelDefinitions& defs,
                                                               bridge::natnet::Version v);
// NAT_RESPONSE: a 4-byte result code (0 = done) or a NUL-terminated string.
[[nodiscard]] std::vector<std::uint8_t> write_response_packet(std::int32_t code);
[[nodiscard]] std::vector<std::uint8_t> write_response_packet(const std::string& text);
// A header with no payload (NAT_UNRECOGNIZED_REQUEST, NAT_KEEPALIVE, ...).
[[nodiscard]] std::vector<std::uint8_t> write_empty_packet(std::uint16_t id);

}  // namespace teleop::emulators
