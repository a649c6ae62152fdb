// Ping/pong endpoints written directly against one vendor's API (generated types, the vendor's
// own listener, no conversion, no validation, no ring), bypassing Writer/Reader, so teleop_ping
// can show the transport's overhead as a ratio in the same run. Same QoS mapping as the transport.
#pragma once

#include "teleop/transport/detail/backend.hpp"
#include "teleop/transport/qos.hpp"

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace teleop::transport {

// A pong writes this into the reply's session_id, so the ping can report which vendor echoed.
[[nodiscard]] constexpr std::uint32_t pong_tag(Vendor v) noexcept { return v == Vendor::fastdds ? 101 : 102; }
[[nodiscard]] constexpr const char* vendor_from_pong_tag(std::uint32_t tag) noexcept {
  return tag == 101 ? "fastdds" : tag == 102 ? "cyclonedds" : "unknown";
}

struct RawPingOptions {
  ParticipantOptions participant;
  TopicQos qos;
  std::string request_topic;
  std::string reply_topic;
};

class RawPingEndpoint {
 public:
  virtual ~RawPingEndpoint() = default;
  // Pinger only: sends a TaskSpaceState request carrying seq and stamp.
  [[nodiscard]] virtual bool send(std::uint64_t seq, std::int64_t stamp_ns) noexcept = 0;
  // True once both the writer and the reader have a match.
  [[nodiscard]] virtual bool wait_for_match(std::chrono::milliseconds timeout) = 0;
};

// on_reply(seq, stamp_ns, pong tag) runs on the vendor's listener thread for every reply.
[[nodiscard]] std::unique_ptr<RawPingEndpoint> make_raw_pinger(
    const RawPingOptions& o, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply);
// Echoes every request on the reply topic from inside the vendor's listener.
[[nodiscard]] std::unique_ptr<RawPingEndpoint> make_raw_ponger(const RawPingOptions& o);

namespace detail {
std::unique_ptr<RawPingEndpoint> make_fastdds_raw(
    const RawPingOptions& o, bool echo, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply);
std::unique_ptr<RawPingEndpoint> make_cyclonedds_raw(
    const RawPingOptions& o, bool echo, std::function<void(std::uint64_t, std::int64_t, std::uint32_t)> on_reply);
}  // namespace detail

}  // namespace teleop::transport
