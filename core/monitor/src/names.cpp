// Names of modes and causes for logs, summary.json and MonitorReport.
#include "teleop/monitor/supervisor.hpp"

namespace teleop::monitor {

std::string_view to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kSync:
      return "sync";
    case Mode::kRun:
      return "run";
    case Mode::kDegraded:
      return "degraded";
    case Mode::kHold:
      return "hold";
    case Mode::kFault:
      return "fault";
  }
  return "?";
}

std::string_view to_string(Cause c) noexcept {
  switch (c) {
    case Cause::kNone:
      return "none";
    case Cause::kPeerReady:
      return "peer_ready";
    case Cause::kPeerLost:
      return "peer_lost";
    case Cause::kLateRate:
      return "late_rate";
    case Cause::kDissipation:
      return "dissipation";
    case Cause::kBound:
      return "bound";
    case Cause::kPrecondition:
      return "precondition";
    case Cause::kViolationPersists:
      return "violation_persists";
    case Cause::kChatter:
      return "chatter";
    case Cause::kSensorFrozen:
      return "sensor_frozen";
    case Cause::kSampledUnstable:
      return "sampled_unstable";
    case Cause::kPeerHolds:
      return "peer_holds";
    case Cause::kRecovered:
      return "recovered";
    case Cause::kNonFinite:
      return "non_finite";
    case Cause::kReset:
      return "reset";
  }
  return "?";
}

}  // namespace teleop::monitor
