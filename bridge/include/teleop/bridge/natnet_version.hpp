// The NatNet versions we speak and what each changes on the wire. A version outside the list
// is refused everywhere (emulator CLI, client config, parsers): guessing a layout misreads
// every field after the first difference. Evidence per version: docs/bridge.md, "NatNet versions".
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace teleop::bridge::natnet {

struct Version {
  std::uint8_t major{0}, minor{0}, build{0}, revision{0};
  [[nodiscard]] constexpr bool operator==(const Version&) const noexcept = default;
  [[nodiscard]] constexpr bool same_layout(const Version& o) const noexcept {
    return major == o.major && minor == o.minor;
  }
  // FRAMEOFDATA: an int32 byte size after every section count, the assets section, and the
  // precision timestamp in the suffix (OptiTrack's PacketClient gates all three on 4.1+).
  [[nodiscard]] constexpr bool has_section_sizes() const noexcept { return major == 4 && minor == 1; }
  // MODELDEF: an int32 byte size after every dataset type (4.1+).
  [[nodiscard]] constexpr bool has_dataset_sizes() const noexcept { return has_section_sizes(); }
  // MODELDEF rigid bodies: marker names after the marker labels (4.0+).
  [[nodiscard]] constexpr bool has_rigid_body_marker_names() const noexcept { return major >= 4; }
  // Motive answers "Bitstream,M.m" from a 4.x server only (NatNet 3.x servers are Motive 2.x).
  [[nodiscard]] constexpr bool can_switch_bitstream() const noexcept { return major >= 4; }
};

inline constexpr std::array<Version, 4> kSupportedVersions{{{3, 0, 0, 0}, {3, 1, 0, 0}, {4, 0, 0, 0}, {4, 1, 0, 0}}};
inline constexpr const char* kSupportedVersionsText = "3.0, 3.1, 4.0, 4.1";

[[nodiscard]] constexpr bool is_supported(Version v) noexcept {
  for (const auto& s : kSupportedVersions)
    if (s.same_layout(v)) return true;
  return false;
}

// "M.m" (digits only) into v; false if malformed. Supported or not is the caller's question.
[[nodiscard]] bool parse_version_text(std::string_view text, Version& v) noexcept;

// A supported "M.m", or std::invalid_argument "<field>: <why> (supported: 3.0, 3.1, 4.0, 4.1)".
[[nodiscard]] Version parse_supported_version(std::string_view text, const std::string& field);

// Throws std::invalid_argument naming the field unless v is supported (or 0.0 when allow_unset).
void require_supported(Version v, const std::string& field, bool allow_unset);

[[nodiscard]] std::string to_text(Version v);  // "M.m"

}  // namespace teleop::bridge::natnet
