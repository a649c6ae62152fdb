// How the emulated Motive answers a NAT_REQUEST command string. Pure (no sockets), so the
// rules are unit-tested on their own: the stream-version switch "Bitstream,M.m" that the NatNet
// SDK clients send, the "Bitstream" query, and the timeline commands the SDK's Python client
// sends after a switch.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/bridge/natnet_version.hpp"

namespace teleop::emulators {

inline constexpr std::int32_t kCommandDone = 0;
inline constexpr std::int32_t kCommandFailed = 1;

struct CommandAnswer {
  std::vector<std::uint8_t> packet;  // NAT_RESPONSE or NAT_UNRECOGNIZED_REQUEST
  bridge::natnet::Version stream;    // the stream version after the command
  std::string log;                   // one line for the emulator's stderr when refused
};

// `native`: the server's own version (a 3.x server is Motive 2.x, which cannot switch);
// `stream`: what it streams now; `multicast`: the stream goes to a group.
[[nodiscard]] CommandAnswer answer_command(std::string_view command, bridge::natnet::Version native,
                                           bridge::natnet::Version stream, bool multicast);

}  // namespace teleop::emulators
