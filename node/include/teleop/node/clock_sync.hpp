// The node's session clock and the clock-offset exchange of the handshake: the follower's clock
// is the session's; a leader started with --clock-sync measures its offset to it (NTP-style
// ClockSync ping-pong, core/delay's min filter) and stamps, ages and schedules in that clock,
// so two machines without a common time source still see the true one-way delays.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>

#include "teleop/delay/clock_offset.hpp"
#include "teleop/transport/participant.hpp"

namespace teleop::node {

// The node's clock: CLOCK_MONOTONIC + anchor, the anchor being CLOCK_REALTIME - CLOCK_MONOTONIC
// read once, when the clock is made. A step of the system clock mid-session (an NTP step, date -s)
// does not move it: read directly, such a step made every sample of the peer look 0.5 s late (or
// early) at once. NTP's frequency corrections still reach it, as they reach CLOCK_MONOTONIC.
// Then + shift (--clock-shift-ms) and + drift (--clock-drift-ppm): test stand-ins for a machine
// whose clock is off or whose oscillator runs fast; - offset (local - follower, measured).
// Read from the loop and the DDS threads: atomics only.
class SessionClock {
 public:
  SessionClock() noexcept;
  [[nodiscard]] std::int64_t now_ns() const noexcept;
  // The local clock before the offset correction (what the exchange measures).
  [[nodiscard]] std::int64_t local_ns() const noexcept;
  // local_ns() and now_ns() at a given CLOCK_MONOTONIC reading (a loop deadline, say).
  [[nodiscard]] std::int64_t local_at(std::int64_t monotonic_ns) const noexcept;
  [[nodiscard]] std::int64_t now_at(std::int64_t monotonic_ns) const noexcept {
    return local_at(monotonic_ns) - offset_ns();
  }
  void set_shift_ns(std::int64_t ns) noexcept { shift_ns_.store(ns, std::memory_order_relaxed); }
  void set_offset_ns(std::int64_t ns) noexcept { offset_ns_.store(ns, std::memory_order_relaxed); }
  // Runs the clock fast by ppm from now on (0: at the rate of CLOCK_MONOTONIC).
  void set_drift_ppm(double ppm) noexcept;
  [[nodiscard]] std::int64_t shift_ns() const noexcept { return shift_ns_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::int64_t offset_ns() const noexcept { return offset_ns_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::int64_t anchor_ns() const noexcept { return anchor_ns_; }

 private:
  std::int64_t anchor_ns_ = 0;  // CLOCK_REALTIME - CLOCK_MONOTONIC at construction
  std::atomic<std::int64_t> shift_ns_{0};
  std::atomic<std::int64_t> offset_ns_{0};
  std::atomic<double> drift_ppm_{0.0};
  std::atomic<std::int64_t> drift_from_ns_{0};  // CLOCK_MONOTONIC when the drift began
};

// Follower: answers the leader's ClockSync requests from the DDS listener thread with its
// receive and send times (t2, t3) on its session clock.
class ClockServer {
 public:
  ClockServer(transport::Participant& part, const transport::TopicQos& qos, const SessionClock& clock);
  [[nodiscard]] std::uint64_t answered() const noexcept { return answered_.load(std::memory_order_relaxed); }

 private:
  const SessionClock& clock_;
  std::atomic<std::uint64_t> answered_{0};
  transport::Writer<transport::ClockSync> writer_;
  transport::Reader<transport::ClockSync> reader_;
};

struct ClockProbeResult {
  std::optional<delay::OffsetEstimate> estimate;  // offset = local - follower
  std::uint64_t requests = 0, replies = 0, rejected = 0;
};

// Leader, before the session: `exchanges` requests at rate_hz (after the reply path matched, up
// to timeout_s), then the min-filter estimate. Not a real-time path (it allocates, it sleeps).
[[nodiscard]] ClockProbeResult probe_clock_offset(transport::Participant& part, const transport::TopicQos& qos,
                                                  const SessionClock& clock, int exchanges, double rate_hz,
                                                  double timeout_s);

}  // namespace teleop::node
