// Topic names, identical for both vendors (ROS 2 style rt/...), and their QoS class.
#pragma once

#include "teleop/transport/messages.hpp"
#include "teleop/transport/qos.hpp"

#include <string>

namespace teleop::transport::topics {

inline constexpr const char* kLeaderState = "rt/teleop/leader/state";        // TaskSpaceState, qos state
inline constexpr const char* kFollowerState = "rt/teleop/follower/state";    // TaskSpaceState, qos state
inline constexpr const char* kLeaderAnnounce = "rt/teleop/leader/announce";  // SessionAnnounce, qos announce
inline constexpr const char* kFollowerAnnounce = "rt/teleop/follower/announce";
inline constexpr const char* kLeaderMonitor = "rt/teleop/leader/monitor";  // MonitorReport, qos monitor
inline constexpr const char* kFollowerMonitor = "rt/teleop/follower/monitor";
inline constexpr const char* kClockRequest = "rt/teleop/clock/request";  // ClockSync, qos clock_sync
inline constexpr const char* kClockReply = "rt/teleop/clock/reply";
inline constexpr const char* kOperatorCommand = "rt/teleop/operator/command";  // OperatorCommand, qos command

[[nodiscard]] inline const char* state(Role from) noexcept {
  return from == Role::leader ? kLeaderState : kFollowerState;
}
[[nodiscard]] inline const char* announce(Role from) noexcept {
  return from == Role::leader ? kLeaderAnnounce : kFollowerAnnounce;
}
[[nodiscard]] inline const char* monitor(Role from) noexcept {
  return from == Role::leader ? kLeaderMonitor : kFollowerMonitor;
}

// teleop_ping: the mode ("transport" | "raw") is part of the name so that a ping and a pong
// in different modes never match (and ping says so instead of measuring nonsense).
[[nodiscard]] inline std::string ping_request(const std::string& mode) { return "rt/teleop/ping/" + mode + "/request"; }
[[nodiscard]] inline std::string ping_reply(const std::string& mode) { return "rt/teleop/ping/" + mode + "/reply"; }

}  // namespace teleop::transport::topics
