// Inbound sample checks (see validation.hpp).
#include "teleop/transport/validation.hpp"

#include <cmath>
#include <cstring>

namespace teleop::transport {

const char* to_string(RejectReason r) noexcept {
  switch (r) {
    case RejectReason::non_finite:
      return "non_finite";
    case RejectReason::bad_dimension:
      return "bad_dimension";
    case RejectReason::wrong_role:
      return "wrong_role";
    case RejectReason::out_of_range:
      return "out_of_range";
    case RejectReason::bad_count:
      return "bad_count";
    case RejectReason::duplicate_seq:
      return "duplicate_seq";
    case RejectReason::old_seq:
      return "old_seq";
    case RejectReason::queue_full:
      return "queue_full";
  }
  return "unknown";
}

namespace {

template <std::size_t N>
[[nodiscard]] bool all_finite(const std::array<double, N>& a) noexcept {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

template <std::size_t N>
[[nodiscard]] bool within(const std::array<double, N>& a, double bound) noexcept {
  for (double v : a) {
    if (std::fabs(v) > bound) return false;
  }
  return true;
}

[[nodiscard]] std::optional<RejectReason> check_role(Role role, const ValidationRules& r) noexcept {
  if (role != Role::leader && role != Role::follower) return RejectReason::wrong_role;
  if (r.expected_role && role != *r.expected_role) return RejectReason::wrong_role;
  return std::nullopt;
}

[[nodiscard]] std::optional<RejectReason> check_dim(std::uint8_t dim, const ValidationRules& r) noexcept {
  if (dim != 2 && dim != 3) return RejectReason::bad_dimension;
  if (r.expected_dim && dim != *r.expected_dim) return RejectReason::bad_dimension;
  return std::nullopt;
}

}  // namespace

std::optional<RejectReason> check_content(const TaskSpaceState& s, const ValidationRules& r) noexcept {
  if (auto bad = check_role(s.role, r)) return bad;
  if (auto bad = check_dim(s.dim, r)) return bad;
  if (s.storage_count > kStorageTermsMax) return RejectReason::bad_count;
  if (!all_finite(s.x) || !all_finite(s.xdot) || !all_finite(s.force) || !all_finite(s.storage) ||
      !std::isfinite(s.energy_in))
    return RejectReason::non_finite;
  if (!within(s.x, r.max_abs) || !within(s.xdot, r.max_abs) || !within(s.force, r.max_abs) || s.energy_in < 0.0)
    return RejectReason::out_of_range;  // E_in integrates max(-p, 0): never negative
  return std::nullopt;
}

std::optional<RejectReason> check_content(const SessionAnnounce& s, const ValidationRules& r) noexcept {
  if (auto bad = check_role(s.role, r)) return bad;
  if (auto bad = check_dim(s.dim, r)) return bad;
  if (std::memchr(s.model_name.data(), '\0', s.model_name.size()) == nullptr) return RejectReason::bad_count;
  for (double v : {s.control_rate_hz, s.lambda, s.k_r, s.k_J, s.Tbar_r, s.Tbar_s}) {
    if (!std::isfinite(v)) return RejectReason::non_finite;
  }
  return std::nullopt;
}

std::optional<RejectReason> check_content(const MonitorReport& s, const ValidationRules& r) noexcept {
  if (auto bad = check_role(s.role, r)) return bad;
  if (s.storage_count > kStorageTermsMax) return RejectReason::bad_count;
  if (!all_finite(s.storage) || !std::isfinite(s.inbound_delay_peak_s)) return RejectReason::non_finite;
  if (s.inbound_delay_peak_s < 0.0) return RejectReason::out_of_range;
  return std::nullopt;
}

std::optional<RejectReason> check_content(const ClockSync& s, const ValidationRules& r) noexcept {
  return check_role(s.role, r);
}

std::optional<RejectReason> check_content(const OperatorCommand& s, const ValidationRules& r) noexcept {
  if (auto bad = check_dim(s.dim, r)) return bad;
  if (!all_finite(s.target)) return RejectReason::non_finite;
  if (!within(s.target, r.max_abs) || s.engaged > 1) return RejectReason::out_of_range;
  return std::nullopt;
}

std::optional<RejectReason> SeqTracker::accept(std::uint64_t writer_id, std::uint64_t seq) noexcept {
  for (Slot& s : slots_) {
    if (s.used && s.writer_id == writer_id) {
      if (seq == s.last_seq) return RejectReason::duplicate_seq;
      if (seq < s.last_seq) return RejectReason::old_seq;
      s.last_seq = seq;
      return std::nullopt;
    }
  }
  Slot* free_slot = nullptr;
  for (Slot& s : slots_) {
    if (!s.used) {
      free_slot = &s;
      break;
    }
  }
  if (free_slot == nullptr) {  // more writers than slots: reuse round-robin
    free_slot = &slots_[next_victim_];
    next_victim_ = (next_victim_ + 1) % kMaxWriters;
  }
  *free_slot = Slot{writer_id, seq, true};
  return std::nullopt;
}

void SeqTracker::forget(std::uint64_t writer_id) noexcept {
  for (Slot& s : slots_) {
    if (s.used && s.writer_id == writer_id) s = Slot{};
  }
}

}  // namespace teleop::transport
