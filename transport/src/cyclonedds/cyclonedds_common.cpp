// Cyclone DDS set-up, QoS mapping and conversion (see cyclonedds_common.hpp).
#include "cyclonedds_common.hpp"

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>

namespace teleop::transport::cyclonedds {

namespace {

constexpr const char* kDefaultConfig =
    "<CycloneDDS><Domain Id=\"any\"><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>"
    "</Discovery></Domain></CycloneDDS>";

dds_duration_t duration(std::int64_t ns) noexcept { return ns == kInfinite ? DDS_INFINITY : ns; }

template <std::size_t N>
void copy(const std::array<double, N>& in, double (&out)[N]) noexcept {
  std::memcpy(out, in.data(), sizeof(out));
}
template <std::size_t N>
void copy(const double (&in)[N], std::array<double, N>& out) noexcept {
  std::memcpy(out.data(), in, sizeof(in));
}

}  // namespace

std::string error_text(dds_return_t rc) { return std::string(dds_strretcode(rc)) + " (" + std::to_string(rc) + ")"; }

dds_entity_t create_participant(const ParticipantOptions& o) {
  static std::mutex mutex;
  static std::set<int> domains;
  {
    std::lock_guard lock(mutex);
    if (std::getenv("CYCLONEDDS_URI") == nullptr && !domains.count(o.domain_id)) {
      const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(o.domain_id), kDefaultConfig);
      // PRECONDITION_NOT_MET: the domain exists already in this process; keep its configuration.
      if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET)
        throw TransportError("cyclonedds: cannot create domain " + std::to_string(o.domain_id) + ": " + error_text(d));
      domains.insert(o.domain_id);
    }
  }
  const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), nullptr, nullptr);
  if (p < 0)
    throw TransportError("cyclonedds: cannot create a participant on domain " + std::to_string(o.domain_id) + ": " +
                         error_text(p));
  return p;
}

dds_qos_t* make_qos(const TopicQos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(
      qos, q.durability == Durability::transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, q.history == HistoryKind::keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, q.depth);
  dds_qset_deadline(qos, duration(q.deadline_ns));
  dds_liveliness_kind_t kind = DDS_LIVELINESS_AUTOMATIC;
  if (q.liveliness == LivelinessKind::manual_by_participant) kind = DDS_LIVELINESS_MANUAL_BY_PARTICIPANT;
  if (q.liveliness == LivelinessKind::manual_by_topic) kind = DDS_LIVELINESS_MANUAL_BY_TOPIC;
  dds_qset_liveliness(qos, kind, duration(q.lease_ns));
  return qos;
}

// One field list per message, used in both directions (plain struct <-> generated C struct):
// the names match, only the role (enum vs octet) and fixed arrays need a conversion.
namespace {

template <class To, class From>
void assign(To& to, const From& from) noexcept {
  to = static_cast<To>(from);
}

template <class In, class Out>
void state_fields(const In& in, Out& out) noexcept {
  assign(out.role, in.role);
  out.session_id = in.session_id;
  out.seq = in.seq;
  out.stamp_ns = in.stamp_ns;
  out.period_ns = in.period_ns;
  out.dim = in.dim;
  copy(in.x, out.x);
  copy(in.xdot, out.xdot);
  copy(in.force, out.force);
  copy(in.storage, out.storage);
  out.storage_count = in.storage_count;
  out.energy_in = in.energy_in;
}

template <class In, class Out>
void announce_fields(const In& in, Out& out) noexcept {
  out.protocol_version = in.protocol_version;
  assign(out.role, in.role);
  out.session_id = in.session_id;
  out.dim = in.dim;
  out.control_rate_hz = in.control_rate_hz;
  out.lambda = in.lambda;
  out.k_r = in.k_r;
  out.k_J = in.k_J;
  out.Tbar_r = in.Tbar_r;
  out.Tbar_s = in.Tbar_s;
}

template <class In, class Out>
void report_fields(const In& in, Out& out) noexcept {
  assign(out.role, in.role);
  out.session_id = in.session_id;
  out.seq = in.seq;
  out.stamp_ns = in.stamp_ns;
  out.mode = in.mode;
  copy(in.storage, out.storage);
  out.storage_count = in.storage_count;
  out.violation_flags = in.violation_flags;
  out.violation_count = in.violation_count;
  out.transition_count = in.transition_count;
  out.last_transition_cause = in.last_transition_cause;
  out.inbound_delay_peak_s = in.inbound_delay_peak_s;
}

template <class In, class Out>
void clock_fields(const In& in, Out& out) noexcept {
  assign(out.role, in.role);
  out.id = in.id;
  out.t1_ns = in.t1_ns;
  out.t2_ns = in.t2_ns;
  out.t3_ns = in.t3_ns;
}

template <class In, class Out>
void command_fields(const In& in, Out& out) noexcept {
  out.source_id = in.source_id;
  out.seq = in.seq;
  out.stamp_ns = in.stamp_ns;
  out.dim = in.dim;
  copy(in.target, out.target);
  out.engaged = in.engaged;
}

}  // namespace

void to_wire(const TaskSpaceState& in, teleop_msg_dds__TaskSpaceState_& out) noexcept { state_fields(in, out); }
void from_wire(const teleop_msg_dds__TaskSpaceState_& in, TaskSpaceState& out) noexcept { state_fields(in, out); }

void to_wire(const SessionAnnounce& in, teleop_msg_dds__SessionAnnounce_& out) noexcept {
  announce_fields(in, out);
  static_assert(sizeof(out.model_name) == kModelNameMax + 1);
  std::memset(out.model_name, 0, sizeof(out.model_name));
  std::memcpy(out.model_name, in.model_name.data(), kModelNameMax);  // in is NUL-terminated at [63] at the latest
}

void from_wire(const teleop_msg_dds__SessionAnnounce_& in, SessionAnnounce& out) noexcept {
  announce_fields(in, out);
  char name[kModelNameMax + 1] = {};
  std::memcpy(name, in.model_name, kModelNameMax);
  set_model_name(out, name);
}

void to_wire(const MonitorReport& in, teleop_msg_dds__MonitorReport_& out) noexcept { report_fields(in, out); }
void from_wire(const teleop_msg_dds__MonitorReport_& in, MonitorReport& out) noexcept { report_fields(in, out); }

void to_wire(const ClockSync& in, teleop_msg_dds__ClockSync_& out) noexcept { clock_fields(in, out); }
void from_wire(const teleop_msg_dds__ClockSync_& in, ClockSync& out) noexcept { clock_fields(in, out); }

void to_wire(const OperatorCommand& in, teleop_msg_dds__OperatorCommand_& out) noexcept { command_fields(in, out); }
void from_wire(const teleop_msg_dds__OperatorCommand_& in, OperatorCommand& out) noexcept { command_fields(in, out); }

}  // namespace teleop::transport::cyclonedds
