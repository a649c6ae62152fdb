#include "teleop/emulators/natnet_commands.hpp"

#include "teleop/bridge/natnet_types.hpp"
#include "teleop/emulators/natnet_writer.hpp"

namespace teleop::emulators {

namespace bn = teleop::bridge::natnet;

namespace {

bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

CommandAnswer refuse(bn::Version stream, std::string why) {
  return {write_response_packet(kCommandFailed), stream, std::move(why)};
}

}  // namespace

CommandAnswer answer_command(std::string_view command, bn::Version native, bn::Version stream, bool multicast) {
  if (command == "Bitstream") return {write_response_packet("Bitstream," + bn::to_text(stream)), stream, {}};
  if (starts_with(command, "Bitstream,")) {
    // A NatNet 3.x server is Motive 2.x, which has no such command.
    if (!native.can_switch_bitstream())
      return {write_empty_packet(bn::kUnrecognizedRequest), stream,
              "'" + std::string(command) + "': a NatNet " + bn::to_text(native) + " server cannot switch versions"};
    // One stream serves every group member; the SDK clients only ask in unicast.
    if (multicast) return refuse(stream, "'" + std::string(command) + "': refused in multicast");
    bn::Version want;
    const auto arg = command.substr(10);
    if (!bn::parse_version_text(arg, want) || !bn::is_supported(want))
      return refuse(stream, "'" + std::string(command) + "': not a supported version (supported: " +
                                std::string(bn::kSupportedVersionsText) + ")");
    return {write_response_packet(kCommandDone), want, {}};
  }
  // Live mode: the timeline commands are accepted and change nothing.
  if (command == "TimelinePlay" || command == "TimelineStop" || starts_with(command, "SetPlaybackCurrentFrame,"))
    return {write_response_packet(kCommandDone), stream, {}};
  return {write_empty_packet(bn::kUnrecognizedRequest), stream, "unknown command '" + std::string(command) + "'"};
}

}  // namespace teleop::emulators
