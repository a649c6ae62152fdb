// Cyclone DDS helpers shared by the backend and the raw ping: domain/participant set-up
// (ParticipantIndex auto unless CYCLONEDDS_URI says otherwise), QoS mapping, type conversion.
#pragma once

#include "teleop/transport/detail/backend.hpp"

#include <dds/dds.h>
#include <teleop_idl_cyclonedds/teleop.h>

namespace teleop::transport::cyclonedds {

// Creates the domain once per process with the project's default configuration when
// CYCLONEDDS_URI is unset (Cyclone's default ParticipantIndex none makes loopback discovery
// take 7-9 s), then a participant on it. Throws TransportError.
[[nodiscard]] dds_entity_t create_participant(const ParticipantOptions& o);

// The QoS with every policy set from `q`. Caller owns the result (dds_delete_qos).
[[nodiscard]] dds_qos_t* make_qos(const TopicQos& q);

[[nodiscard]] std::string error_text(dds_return_t rc);

void to_wire(const TaskSpaceState& in, teleop_msg_dds__TaskSpaceState_& out) noexcept;
void to_wire(const SessionAnnounce& in, teleop_msg_dds__SessionAnnounce_& out) noexcept;
void to_wire(const MonitorReport& in, teleop_msg_dds__MonitorReport_& out) noexcept;
void to_wire(const ClockSync& in, teleop_msg_dds__ClockSync_& out) noexcept;
void to_wire(const OperatorCommand& in, teleop_msg_dds__OperatorCommand_& out) noexcept;
void from_wire(const teleop_msg_dds__TaskSpaceState_& in, TaskSpaceState& out) noexcept;
void from_wire(const teleop_msg_dds__SessionAnnounce_& in, SessionAnnounce& out) noexcept;
void from_wire(const teleop_msg_dds__MonitorReport_& in, MonitorReport& out) noexcept;
void from_wire(const teleop_msg_dds__ClockSync_& in, ClockSync& out) noexcept;
void from_wire(const teleop_msg_dds__OperatorCommand_& in, OperatorCommand& out) noexcept;

}  // namespace teleop::transport::cyclonedds
