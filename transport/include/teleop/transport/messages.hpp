// Plain C++ mirrors of the wire types in idl/teleop.idl. Everything above transport/ uses these;
// the vendors' generated types never leave the backends. Fixed-size and trivially copyable
// (except SessionAnnounce's name, kept as a char array for the same reason) so they fit a
// lock-free ring.
#pragma once

#include <array>
#include <cstdint>

namespace teleop::transport {

inline constexpr std::size_t kTaskDimMax = 3;       // idl TASK_DIM_MAX
inline constexpr std::size_t kStorageTermsMax = 9;  // idl STORAGE_TERMS_MAX
inline constexpr std::size_t kModelNameMax = 63;    // idl MODEL_NAME_MAX (without the terminator)
// 2: TaskSpaceState.energy_in, MonitorReport.inbound_delay_peak_s; 3: storage[9] (the measurement allowance)
inline constexpr std::uint32_t kProtocolVersion = 3;

enum class Role : std::uint8_t { unknown = 0, leader = 1, follower = 2 };

[[nodiscard]] constexpr const char* role_name(Role r) noexcept {
  switch (r) {
    case Role::leader:
      return "leader";
    case Role::follower:
      return "follower";
    default:
      return "unknown";
  }
}

// One control tick's task-space state (X, Xdot, external force), sent every period.
struct TaskSpaceState {
  Role role{Role::unknown};
  std::uint32_t session_id{0};
  std::uint64_t seq{0};      // per writer, strictly increasing
  std::int64_t stamp_ns{0};  // sender clock
  std::int64_t period_ns{0};
  std::uint8_t dim{0};  // 2 or 3
  std::array<double, kTaskDimMax> x{};
  std::array<double, kTaskDimMax> xdot{};
  std::array<double, kTaskDimMax> force{};         // F_h at the leader, F_e at the follower
  std::array<double, kStorageTermsMax> storage{};  // local storage-function terms (4.11), (4.17)
  std::uint8_t storage_count{0};
  double energy_in{0.0};  // passivity observer: E_in at the sender's port (J), non-decreasing, >= 0
  bool operator==(const TaskSpaceState&) const = default;
};

// Session parameters, published RELIABLE + TRANSIENT_LOCAL before a session starts.
struct SessionAnnounce {
  std::uint32_t protocol_version{kProtocolVersion};
  Role role{Role::unknown};
  std::uint32_t session_id{0};
  std::uint8_t dim{0};
  double control_rate_hz{0.0};
  double lambda{0.0};                                // (4.3)
  double k_r{0.0};                                   // (4.7)
  double k_J{0.0};                                   // (4.7)
  double Tbar_r{0.0};                                // delay bound leader -> follower (s)
  double Tbar_s{0.0};                                // delay bound follower -> leader (s)
  std::array<char, kModelNameMax + 1> model_name{};  // NUL-terminated
  bool operator==(const SessionAnnounce&) const = default;
};

// A node's monitor / supervisor state. mode and last_transition_cause are owned by the supervisor.
struct MonitorReport {
  Role role{Role::unknown};
  std::uint32_t session_id{0};
  std::uint64_t seq{0};
  std::int64_t stamp_ns{0};
  std::uint8_t mode{0};
  std::array<double, kStorageTermsMax> storage{};
  std::uint8_t storage_count{0};
  std::uint32_t violation_flags{0};
  std::uint32_t violation_count{0};
  std::uint32_t transition_count{0};
  std::uint8_t last_transition_cause{0};
  double inbound_delay_peak_s{0.0};  // the sender's measured inbound delay peak: the peer's outbound one
  bool operator==(const MonitorReport&) const = default;
};

// NTP-style probe: requester stamps t1, responder stamps receipt t2 and reply t3.
struct ClockSync {
  Role role{Role::unknown};
  std::uint64_t id{0};
  std::int64_t t1_ns{0};
  std::int64_t t2_ns{0};
  std::int64_t t3_ns{0};
  bool operator==(const ClockSync&) const = default;
};

// A person's command from the dashboard's page (teleop_leader --input browser): the page's
// target and its dead-man. Only the target's displacement while engaged moves the leader.
struct OperatorCommand {
  std::uint32_t source_id{0};                // the dashboard's client; a change is a new connection
  std::uint64_t seq{0};                      // per writer, strictly increasing
  std::int64_t stamp_ns{0};                  // CLOCK_REALTIME at the dashboard
  std::uint8_t dim{0};                       // 2 or 3
  std::array<double, kTaskDimMax> target{};  // m, the leader's task frame
  std::uint8_t engaged{0};                   // 1 held, 0 released
  bool operator==(const OperatorCommand&) const = default;
};

// Copies a name into SessionAnnounce::model_name, truncating to kModelNameMax.
void set_model_name(SessionAnnounce& a, const char* name) noexcept;

}  // namespace teleop::transport
