// C++ face of the pneumatic-unit protocol: the C codec in bridge/protocol (shared with the
// firmware) wrapped in a deframer class and message builders. Nothing here allocates, so
// the follower's 1 kHz loop may encode and deframe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "tpu_protocol.h"

namespace teleop::bridge {

using WireBuffer = std::uint8_t[TPU_MAX_WIRE];

// Outcome of feeding one byte to the deframer.
enum class DeframeKind : std::uint8_t { kNeedMore, kMessage, kDropped };

struct DeframeResult {
  DeframeKind kind{DeframeKind::kNeedMore};
  tpu_status status{TPU_OK};  // why the frame was dropped (kDropped only)
};

// Streaming receiver: bytes in, parsed messages out; resynchronises at every 0x00.
class Deframer {
 public:
  Deframer() noexcept { tpu_deframer_init(&d_); }

  [[nodiscard]] DeframeResult push(std::uint8_t byte, tpu_message& out) noexcept {
    const int r = tpu_deframer_push(&d_, byte);
    if (r == 0) return {};
    if (r < 0) return {DeframeKind::kDropped, static_cast<tpu_status>(r)};
    const tpu_status s = tpu_parse(d_.raw, d_.raw_len, &out);
    if (s != TPU_OK) {
      ++parse_errors_;
      return {DeframeKind::kDropped, s};
    }
    return {DeframeKind::kMessage, TPU_OK};
  }

  [[nodiscard]] std::uint32_t frames_ok() const noexcept { return d_.frames_ok; }
  [[nodiscard]] std::uint32_t crc_errors() const noexcept { return d_.crc_errors; }
  [[nodiscard]] std::uint32_t framing_errors() const noexcept {
    return d_.cobs_errors + d_.overflow_errors + d_.short_errors;
  }
  [[nodiscard]] std::uint32_t parse_errors() const noexcept { return parse_errors_; }

 private:
  tpu_deframer d_{};
  std::uint32_t parse_errors_{0};
};

// Encodes m into buf; an empty span means m was invalid (field out of range).
[[nodiscard]] inline std::span<const std::uint8_t> encode(const tpu_message& m, WireBuffer& buf) noexcept {
  const std::size_t n = tpu_encode(&m, buf, sizeof(buf));
  return {buf, n};
}

[[nodiscard]] inline tpu_message make_message(tpu_type type, std::uint16_t seq) noexcept {
  tpu_message m{};
  m.version = TPU_PROTOCOL_VERSION;
  m.type = static_cast<std::uint8_t>(type);
  m.seq = seq;
  return m;
}

// Signed duty fraction in [-1, 1] -> wire units (1e-4), clamped.
[[nodiscard]] inline std::int16_t duty_to_wire(double duty) noexcept {
  if (!(duty == duty)) return 0;  // NaN -> vent rather than garbage
  if (duty > 1.0) duty = 1.0;
  if (duty < -1.0) duty = -1.0;
  const double scaled = duty * TPU_DUTY_FULL;
  return static_cast<std::int16_t>(scaled >= 0 ? scaled + 0.5 : scaled - 0.5);
}

[[nodiscard]] inline double duty_from_wire(std::int16_t d) noexcept { return static_cast<double>(d) / TPU_DUTY_FULL; }

}  // namespace teleop::bridge
