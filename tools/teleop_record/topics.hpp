// What teleop_record subscribes to: every topic the nodes, teleop_clock and teleop_ping
// publish (transport/topics.hpp), with its wire type and QoS class; and the field list of each
// wire type, which the CSV and MAT exports walk; and the person's commands the dashboard
// publishes with --allow-input (so a recording of a browser-driven session can drive it again).
#pragma once

#include "teleop/transport/messages.hpp"
#include "teleop/transport/qos.hpp"
#include "teleop/transport/raw_capture.hpp"
#include "teleop/transport/topics.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace teleop::record_tool {

struct TopicSpec {
  std::string dds_topic;
  transport::WireType type;
  const char* qos_class;
};

[[nodiscard]] inline std::vector<TopicSpec> teleop_topics() {
  namespace t = transport::topics;
  using W = transport::WireType;
  std::vector<TopicSpec> v = {
      {t::kLeaderState, W::task_space_state, transport::kQosState},
      {t::kFollowerState, W::task_space_state, transport::kQosState},
      {t::kLeaderAnnounce, W::session_announce, transport::kQosAnnounce},
      {t::kFollowerAnnounce, W::session_announce, transport::kQosAnnounce},
      {t::kLeaderMonitor, W::monitor_report, transport::kQosMonitor},
      {t::kFollowerMonitor, W::monitor_report, transport::kQosMonitor},
      {t::kClockRequest, W::clock_sync, transport::kQosClockSync},
      {t::kClockReply, W::clock_sync, transport::kQosClockSync},
      {t::kOperatorCommand, W::operator_command, transport::kQosCommand},
  };
  for (const char* mode : {"transport", "raw"}) {
    v.push_back({t::ping_request(mode), W::task_space_state, transport::kQosPing});
    v.push_back({t::ping_reply(mode), W::task_space_state, transport::kQosPing});
  }
  return v;
}

// f(name, value) for every field in IDL order. value is one of std::uint8_t, std::uint32_t,
// std::uint64_t, std::int64_t, double, std::span<const double> (fixed arrays), std::string_view.
template <class F>
void visit_fields(const transport::TaskSpaceState& s, F&& f) {
  f("role", static_cast<std::uint8_t>(s.role));
  f("session_id", s.session_id);
  f("seq", s.seq);
  f("stamp_ns", s.stamp_ns);
  f("period_ns", s.period_ns);
  f("dim", s.dim);
  f("x", std::span<const double>(s.x));
  f("xdot", std::span<const double>(s.xdot));
  f("force", std::span<const double>(s.force));
  f("storage", std::span<const double>(s.storage));
  f("storage_count", s.storage_count);
  f("energy_in", s.energy_in);
}

template <class F>
void visit_fields(const transport::SessionAnnounce& s, F&& f) {
  f("protocol_version", s.protocol_version);
  f("role", static_cast<std::uint8_t>(s.role));
  f("session_id", s.session_id);
  f("dim", s.dim);
  f("control_rate_hz", s.control_rate_hz);
  f("lambda", s.lambda);
  f("k_r", s.k_r);
  f("k_J", s.k_J);
  f("Tbar_r", s.Tbar_r);
  f("Tbar_s", s.Tbar_s);
  f("model_name", std::string_view(s.model_name.data()));
}

template <class F>
void visit_fields(const transport::MonitorReport& s, F&& f) {
  f("role", static_cast<std::uint8_t>(s.role));
  f("session_id", s.session_id);
  f("seq", s.seq);
  f("stamp_ns", s.stamp_ns);
  f("mode", s.mode);
  f("storage", std::span<const double>(s.storage));
  f("storage_count", s.storage_count);
  f("violation_flags", s.violation_flags);
  f("violation_count", s.violation_count);
  f("transition_count", s.transition_count);
  f("last_transition_cause", s.last_transition_cause);
  f("inbound_delay_peak_s", s.inbound_delay_peak_s);
}

template <class F>
void visit_fields(const transport::OperatorCommand& s, F&& f) {
  f("source_id", s.source_id);
  f("seq", s.seq);
  f("stamp_ns", s.stamp_ns);
  f("dim", s.dim);
  f("target", std::span<const double>(s.target));
  f("engaged", s.engaged);
}

template <class F>
void visit_fields(const transport::ClockSync& s, F&& f) {
  f("role", static_cast<std::uint8_t>(s.role));
  f("id", s.id);
  f("t1_ns", s.t1_ns);
  f("t2_ns", s.t2_ns);
  f("t3_ns", s.t3_ns);
}

// The wire type whose DDS type name (= MCAP schema name) is `name`, if it is one of ours.
[[nodiscard]] inline bool wire_type_of(std::string_view name, transport::WireType& out) {
  using W = transport::WireType;
  for (W t : {W::task_space_state, W::session_announce, W::monitor_report, W::clock_sync, W::operator_command}) {
    if (name == transport::wire_type_name(t)) {
      out = t;
      return true;
    }
  }
  return false;
}

// Calls f(plain) with the decoded sample of `type`; false when the bytes do not decode.
template <class F>
[[nodiscard]] bool with_decoded(transport::WireType type, std::span<const std::uint8_t> cdr, F&& f) {
  using W = transport::WireType;
  switch (type) {
    case W::task_space_state: {
      transport::TaskSpaceState m;
      if (!transport::decode_cdr(cdr, m)) return false;
      f(m);
      return true;
    }
    case W::session_announce: {
      transport::SessionAnnounce m;
      if (!transport::decode_cdr(cdr, m)) return false;
      f(m);
      return true;
    }
    case W::monitor_report: {
      transport::MonitorReport m;
      if (!transport::decode_cdr(cdr, m)) return false;
      f(m);
      return true;
    }
    case W::clock_sync: {
      transport::ClockSync m;
      if (!transport::decode_cdr(cdr, m)) return false;
      f(m);
      return true;
    }
    case W::operator_command: {
      transport::OperatorCommand m;
      if (!transport::decode_cdr(cdr, m)) return false;
      f(m);
      return true;
    }
  }
  return false;
}

}  // namespace teleop::record_tool
