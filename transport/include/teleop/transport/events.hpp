// Transport events (matched, peer lost, deadline missed, liveliness, incompatible QoS): never
// silent. Each endpoint counts them in atomics the 1 kHz loop may read; each participant also
// queues them (lock-free, bounded) for a supervisor or logger to poll, and may call a callback.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>

namespace teleop::transport {

enum class EventKind : std::uint8_t {
  writer_matched,    // a reader matched this writer
  writer_unmatched,  // a matched reader went away (peer lost)
  reader_matched,
  reader_unmatched,            // a matched writer went away (peer lost)
  offered_deadline_missed,     // this writer did not write within the deadline
  requested_deadline_missed,   // no sample arrived within the deadline
  liveliness_lost,             // this writer failed to assert liveliness
  liveliness_changed,          // a remote writer became alive / not alive
  offered_incompatible_qos,    // a reader requested more than this writer offers
  requested_incompatible_qos,  // a writer offers less than this reader requests
  sample_lost,                 // the vendor reports samples lost on the wire
};
inline constexpr std::size_t kEventKindCount = 11;

[[nodiscard]] const char* to_string(EventKind k) noexcept;

struct Event {
  EventKind kind{EventKind::writer_matched};
  std::int64_t stamp_ns{0};       // CLOCK_MONOTONIC when the transport saw it
  std::int32_t current_count{0};  // matched / alive writers now (where the vendor gives it)
  std::int32_t change{0};         // +1 / -1 for matched and liveliness events
  std::array<char, 64> topic{};   // NUL-terminated, truncated
  std::array<char, 24> policy{};  // QoS policy name for the incompatible-QoS events, e.g. "RELIABILITY"
};

// Per-endpoint counters; written by vendor threads, readable from any thread without locks.
struct EndpointCounters {
  std::atomic<std::int32_t> matched{0};  // currently matched peers
  std::array<std::atomic<std::uint64_t>, kEventKindCount> by_kind{};
  std::atomic<std::int32_t> alive_writers{0};  // readers: writers alive (liveliness)
  [[nodiscard]] std::uint64_t count(EventKind k) const noexcept {
    return by_kind[static_cast<std::size_t>(k)].load(std::memory_order_relaxed);
  }
};

}  // namespace teleop::transport
