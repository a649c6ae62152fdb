// libFuzzer target: the NatNet MODELDEF (data descriptions) parser, and the NAT_RESPONSE
// parser with the version text a "Bitstream" answer carries. The first byte picks the NatNet
// version the parser assumes (3.0, 3.1, 4.0, 4.1, and 4.2, which must be refused); the rest is
// the MODELDEF payload (what follows the 4-byte packet header), which is also parsed as a
// response payload. Contract: an error code, never a read past the end; what parses is
// consistent (names found by find_rigid_body, counts within what the payload could hold).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "teleop/bridge/natnet_modeldef.hpp"
#include "teleop/bridge/natnet_parser.hpp"

namespace bn = teleop::bridge::natnet;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const bn::Version versions[] = {{3, 0, 0, 0}, {3, 1, 0, 0}, {4, 0, 0, 0}, {4, 1, 0, 0}, {4, 2, 0, 0}};
  const bn::Version v = versions[data[0] % 5];
  const std::span<const std::uint8_t> payload(data + 1, size - 1);
  bn::ModelDefinitions defs;
  const bn::ParseError e = bn::parse_model_definitions(payload, v, defs);
  if (!bn::is_supported(v) && e != bn::ParseError::kUnsupportedVersion) std::abort();
  if (e == bn::ParseError::kOk) {
    // Every dataset takes at least 4 bytes (its type): no more of them than that.
    const std::size_t datasets = defs.marker_sets.size() + defs.rigid_bodies.size() + defs.other_datasets;
    if (datasets > payload.size() / 4) std::abort();
    for (const auto& rb : defs.rigid_bodies) {
      const auto* found = defs.find_rigid_body(rb.name);
      if (found == nullptr || found->name != rb.name) std::abort();
      if (rb.markers.size() > payload.size() / 16) std::abort();
    }
  }
  bn::Response r;
  if (bn::parse_response(payload, r) == bn::ParseError::kOk && !r.has_code) {
    if (r.text.data() < reinterpret_cast<const char*>(payload.data()) ||
        r.text.data() + r.text.size() > reinterpret_cast<const char*>(payload.data() + payload.size()))
      std::abort();
    // "Bitstream,4.1": the client reads the version after the comma.
    const auto comma = r.text.find(',');
    bn::Version answered;
    if (bn::parse_version_text(comma == std::string_view::npos ? r.text : r.text.substr(comma + 1), answered)) {
      try {
        bn::require_supported(answered, "bitstream", false);
      } catch (const std::invalid_argument&) {
      }
    }
  }
  return 0;
}
