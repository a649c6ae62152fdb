#include "teleop/bridge/natnet_version.hpp"

#include <charconv>
#include <stdexcept>

namespace teleop::bridge::natnet {

namespace {

bool parse_byte(std::string_view s, std::uint8_t& out) noexcept {
  if (s.empty() || s.size() > 3) return false;
  unsigned v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size() || v > 255) return false;
  out = static_cast<std::uint8_t>(v);
  return true;
}

}  // namespace

bool parse_version_text(std::string_view text, Version& v) noexcept {
  const auto dot = text.find('.');
  if (dot == std::string_view::npos) return false;
  Version r;
  if (!parse_byte(text.substr(0, dot), r.major) || !parse_byte(text.substr(dot + 1), r.minor)) return false;
  v = r;
  return true;
}

std::string to_text(Version v) { return std::to_string(v.major) + "." + std::to_string(v.minor); }

Version parse_supported_version(std::string_view text, const std::string& field) {
  Version v;
  if (!parse_version_text(text, v))
    throw std::invalid_argument(field + ": expected MAJOR.MINOR, got '" + std::string(text) +
                                "' (supported: " + kSupportedVersionsText + ")");
  require_supported(v, field, false);
  return v;
}

void require_supported(Version v, const std::string& field, bool allow_unset) {
  if (allow_unset && v.major == 0 && v.minor == 0) return;
  if (!is_supported(v))
    throw std::invalid_argument(field + ": NatNet " + to_text(v) + " is not supported (supported: " +
                                kSupportedVersionsText + "; each has its own frame layout and others are not guessed)");
}

}  // namespace teleop::bridge::natnet
