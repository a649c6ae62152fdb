// Inbound validation: every received sample is checked before it reaches the loop (finite
// numbers, dimension 2|3, expected role, optional value bound, strictly increasing seq per
// writer). Rejects are counted by reason; nothing is dropped silently. No allocation.
#pragma once

#include "teleop/transport/messages.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <optional>

namespace teleop::transport {

enum class RejectReason : std::uint8_t {
  non_finite,     // NaN or Inf in a numeric field
  bad_dimension,  // dim not 2 or 3, or not the expected one
  wrong_role,     // role is not the one this reader expects
  out_of_range,   // |value| above the configured bound
  bad_count,      // storage_count above capacity, or an unterminated name
  duplicate_seq,  // seq equal to the last accepted one from that writer
  old_seq,        // seq below the last accepted one from that writer
  queue_full,     // valid, but the loop did not take samples fast enough
};
inline constexpr std::size_t kRejectReasonCount = 8;

[[nodiscard]] const char* to_string(RejectReason r) noexcept;

struct ValidationRules {
  std::optional<Role> expected_role;                         // reject other roles when set
  std::optional<std::uint8_t> expected_dim;                  // reject other dimensions when set (else 2|3)
  double max_abs = std::numeric_limits<double>::infinity();  // bound on |x|, |xdot|, |force|
  bool check_seq = true;                                     // strictly increasing seq per writer
};

// Content checks (no seq); std::nullopt when the sample is acceptable.
[[nodiscard]] std::optional<RejectReason> check_content(const TaskSpaceState& s, const ValidationRules& r) noexcept;
[[nodiscard]] std::optional<RejectReason> check_content(const SessionAnnounce& s, const ValidationRules& r) noexcept;
[[nodiscard]] std::optional<RejectReason> check_content(const MonitorReport& s, const ValidationRules& r) noexcept;
[[nodiscard]] std::optional<RejectReason> check_content(const ClockSync& s, const ValidationRules& r) noexcept;
// OperatorCommand carries no role: expected_role is not checked; max_abs bounds |target|.
[[nodiscard]] std::optional<RejectReason> check_content(const OperatorCommand& s, const ValidationRules& r) noexcept;

// Sequence number of a message, for the per-writer monotonic check (nullopt: not sequenced).
[[nodiscard]] inline std::optional<std::uint64_t> sequence_of(const TaskSpaceState& s) noexcept { return s.seq; }
[[nodiscard]] inline std::optional<std::uint64_t> sequence_of(const MonitorReport& s) noexcept { return s.seq; }
[[nodiscard]] inline std::optional<std::uint64_t> sequence_of(const ClockSync& s) noexcept { return s.id; }
[[nodiscard]] inline std::optional<std::uint64_t> sequence_of(const SessionAnnounce&) noexcept { return std::nullopt; }
[[nodiscard]] inline std::optional<std::uint64_t> sequence_of(const OperatorCommand& s) noexcept { return s.seq; }

// Last accepted seq per writer, for a fixed number of writers (oldest slot reused beyond that).
class SeqTracker {
 public:
  static constexpr std::size_t kMaxWriters = 16;
  // Accepts (and records) seq when it is above the writer's last accepted one.
  [[nodiscard]] std::optional<RejectReason> accept(std::uint64_t writer_id, std::uint64_t seq) noexcept;
  void forget(std::uint64_t writer_id) noexcept;

 private:
  struct Slot {
    std::uint64_t writer_id{0};
    std::uint64_t last_seq{0};
    bool used{false};
  };
  std::array<Slot, kMaxWriters> slots_{};
  std::size_t next_victim_{0};
};

// Reject counters by reason, readable from any thread.
struct RejectCounters {
  std::array<std::atomic<std::uint64_t>, kRejectReasonCount> by_reason{};
  std::atomic<std::uint64_t> accepted{0};
  [[nodiscard]] std::uint64_t count(RejectReason r) const noexcept {
    return by_reason[static_cast<std::size_t>(r)].load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t total_rejected() const noexcept {
    std::uint64_t n = 0;
    for (const auto& c : by_reason) n += c.load(std::memory_order_relaxed);
    return n;
  }
};

}  // namespace teleop::transport
