// libFuzzer target: the NatNet datagram parsers. The first byte picks the NatNet version the
// frame parser assumes (3.0, 3.1, 4.0, 4.1, 4.2); the rest is the datagram.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "teleop/bridge/natnet_parser.hpp"

namespace bn = teleop::bridge::natnet;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const bn::Version versions[] = {{3, 0, 0, 0}, {3, 1, 0, 0}, {4, 0, 0, 0}, {4, 1, 0, 0}, {4, 2, 0, 0}};
  const bn::Version v = versions[data[0] % 5];
  const std::span<const std::uint8_t> datagram(data + 1, size - 1);
  bn::PacketView pv;
  if (bn::parse_packet(datagram, pv) != bn::ParseError::kOk) return 0;
  static bn::FrameOfData frame;
  static bn::ServerInfo info;
  // Parse as both kinds regardless of the id: more paths per input.
  if (bn::parse_frame(pv.payload, v, frame) == bn::ParseError::kOk) {
    if (frame.rigid_body_count > bn::kMaxRigidBodies || frame.labeled_marker_count > bn::kMaxLabeledMarkers)
      std::abort();
  }
  (void)bn::parse_server_info(pv.payload, info);
  return 0;
}
