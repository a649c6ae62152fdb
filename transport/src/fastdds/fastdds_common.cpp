// Fast DDS QoS mapping, participant set-up and type conversion (see fastdds_common.hpp).
#include "fastdds_common.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <cstdlib>
#include <cstring>

namespace teleop::transport::fastdds {

namespace {

eprosima::fastrtps::Duration_t duration(std::int64_t ns) {
  if (ns == kInfinite) return eprosima::fastrtps::c_TimeInfinite;
  return eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                                        static_cast<std::uint32_t>(ns % 1'000'000'000));
}

template <class Qos>
void apply(Qos& qos, const TopicQos& q, bool shm) {
  qos.reliability().kind =
      q.reliability == Reliability::reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind =
      q.durability == Durability::transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = q.history == HistoryKind::keep_all ? dds::KEEP_ALL_HISTORY_QOS : dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.depth;
  qos.deadline().period = duration(q.deadline_ns);
  switch (q.liveliness) {
    case LivelinessKind::automatic:
      qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
      break;
    case LivelinessKind::manual_by_participant:
      qos.liveliness().kind = dds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS;
      break;
    case LivelinessKind::manual_by_topic:
      qos.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
      break;
  }
  qos.liveliness().lease_duration = duration(q.lease_ns);
  // Fast DDS wants the assertion period below the lease.
  qos.liveliness().announcement_period =
      q.lease_ns == kInfinite ? eprosima::fastrtps::c_TimeInfinite : duration(q.lease_ns / 2);
  if (shm) {
    qos.data_sharing().automatic();
  } else {
    qos.data_sharing().off();
  }
}

}  // namespace

dds::DomainParticipantQos participant_qos(const ParticipantOptions& o) {
  // The XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE) are loaded lazily by create_participant;
  // without this the default QoS read below would ignore them (security, transports).
  (void)dds::DomainParticipantFactory::get_instance()->load_profiles();
  dds::DomainParticipantQos pqos = dds::DomainParticipantFactory::get_instance()->get_default_participant_qos();
  pqos.name(o.name);
  // A user profile file governs the transports; otherwise SHM off means UDPv4 only.
  if (!fastdds_shm_enabled(o) && std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    pqos.transport().use_builtin_transports = false;
    pqos.transport().user_transports.clear();
    pqos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
  }
  return pqos;
}

dds::DomainParticipant* create_participant(const ParticipantOptions& o) {
  auto* p = dds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<dds::DomainId_t>(o.domain_id), participant_qos(o), nullptr, dds::StatusMask::none());
  if (p == nullptr)
    throw TransportError("fastdds: cannot create a participant on domain " + std::to_string(o.domain_id));
  return p;
}

dds::DataWriterQos writer_qos(dds::Publisher& pub, const TopicQos& q, bool shm) {
  dds::DataWriterQos w = pub.get_default_datawriter_qos();
  apply(w, q, shm);
  return w;
}

dds::DataReaderQos reader_qos(dds::Subscriber& sub, const TopicQos& q, bool shm) {
  dds::DataReaderQos r = sub.get_default_datareader_qos();
  apply(r, q, shm);
  return r;
}

void to_wire(const TaskSpaceState& in, gen::TaskSpaceState_& out) {
  out.role(static_cast<std::uint8_t>(in.role));
  out.session_id(in.session_id);
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.period_ns(in.period_ns);
  out.dim(in.dim);
  out.x() = in.x;
  out.xdot() = in.xdot;
  out.force() = in.force;
  out.storage() = in.storage;
  out.storage_count(in.storage_count);
  out.energy_in(in.energy_in);
}

void from_wire(const gen::TaskSpaceState_& in, TaskSpaceState& out) {
  out.role = static_cast<Role>(in.role());
  out.session_id = in.session_id();
  out.seq = in.seq();
  out.stamp_ns = in.stamp_ns();
  out.period_ns = in.period_ns();
  out.dim = in.dim();
  out.x = in.x();
  out.xdot = in.xdot();
  out.force = in.force();
  out.storage = in.storage();
  out.storage_count = in.storage_count();
  out.energy_in = in.energy_in();
}

void to_wire(const SessionAnnounce& in, gen::SessionAnnounce_& out) {
  out.protocol_version(in.protocol_version);
  out.role(static_cast<std::uint8_t>(in.role));
  out.session_id(in.session_id);
  out.dim(in.dim);
  out.control_rate_hz(in.control_rate_hz);
  out.lambda(in.lambda);
  out.k_r(in.k_r);
  out.k_J(in.k_J);
  out.Tbar_r(in.Tbar_r);
  out.Tbar_s(in.Tbar_s);
  out.model_name(std::string(in.model_name.data(), strnlen(in.model_name.data(), kModelNameMax)));
}

void from_wire(const gen::SessionAnnounce_& in, SessionAnnounce& out) {
  out.protocol_version = in.protocol_version();
  out.role = static_cast<Role>(in.role());
  out.session_id = in.session_id();
  out.dim = in.dim();
  out.control_rate_hz = in.control_rate_hz();
  out.lambda = in.lambda();
  out.k_r = in.k_r();
  out.k_J = in.k_J();
  out.Tbar_r = in.Tbar_r();
  out.Tbar_s = in.Tbar_s();
  set_model_name(out, in.model_name().c_str());
}

void to_wire(const MonitorReport& in, gen::MonitorReport_& out) {
  out.role(static_cast<std::uint8_t>(in.role));
  out.session_id(in.session_id);
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.mode(in.mode);
  out.storage() = in.storage;
  out.storage_count(in.storage_count);
  out.violation_flags(in.violation_flags);
  out.violation_count(in.violation_count);
  out.transition_count(in.transition_count);
  out.last_transition_cause(in.last_transition_cause);
  out.inbound_delay_peak_s(in.inbound_delay_peak_s);
}

void from_wire(const gen::MonitorReport_& in, MonitorReport& out) {
  out.role = static_cast<Role>(in.role());
  out.session_id = in.session_id();
  out.seq = in.seq();
  out.stamp_ns = in.stamp_ns();
  out.mode = in.mode();
  out.storage = in.storage();
  out.storage_count = in.storage_count();
  out.violation_flags = in.violation_flags();
  out.violation_count = in.violation_count();
  out.transition_count = in.transition_count();
  out.last_transition_cause = in.last_transition_cause();
  out.inbound_delay_peak_s = in.inbound_delay_peak_s();
}

void to_wire(const ClockSync& in, gen::ClockSync_& out) {
  out.role(static_cast<std::uint8_t>(in.role));
  out.id(in.id);
  out.t1_ns(in.t1_ns);
  out.t2_ns(in.t2_ns);
  out.t3_ns(in.t3_ns);
}

void from_wire(const gen::ClockSync_& in, ClockSync& out) {
  out.role = static_cast<Role>(in.role());
  out.id = in.id();
  out.t1_ns = in.t1_ns();
  out.t2_ns = in.t2_ns();
  out.t3_ns = in.t3_ns();
}

void to_wire(const OperatorCommand& in, gen::OperatorCommand_& out) {
  out.source_id(in.source_id);
  out.seq(in.seq);
  out.stamp_ns(in.stamp_ns);
  out.dim(in.dim);
  out.target() = in.target;
  out.engaged(in.engaged);
}

void from_wire(const gen::OperatorCommand_& in, OperatorCommand& out) {
  out.source_id = in.source_id();
  out.seq = in.seq();
  out.stamp_ns = in.stamp_ns();
  out.dim = in.dim();
  out.target = in.target();
  out.engaged = in.engaged();
}

}  // namespace teleop::transport::fastdds
