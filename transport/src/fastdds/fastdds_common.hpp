// Fast DDS helpers shared by the backend and the raw ping: participant set-up (SHM switch),
// the explicit QoS mapping, and conversion between plain structs and generated types.
#pragma once

#include "teleop/transport/detail/backend.hpp"

#include <teleop_idl_fastdds/teleop.h>
#include <teleop_idl_fastdds/teleopPubSubTypes.h>

#include <fastcdr/exceptions/Exception.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

namespace teleop::transport::fastdds {

namespace dds = eprosima::fastdds::dds;
namespace gen = teleop::msg::dds_;

// The participant QoS: starts from the default (so FASTRTPS_DEFAULT_PROFILES_FILE applies) and,
// with SHM off and no user profile file, keeps only the UDPv4 transport.
[[nodiscard]] dds::DomainParticipantQos participant_qos(const ParticipantOptions& o);
[[nodiscard]] dds::DomainParticipant* create_participant(const ParticipantOptions& o);

[[nodiscard]] dds::DataWriterQos writer_qos(dds::Publisher& pub, const TopicQos& q, bool shm);
[[nodiscard]] dds::DataReaderQos reader_qos(dds::Subscriber& sub, const TopicQos& q, bool shm);

void to_wire(const TaskSpaceState& in, gen::TaskSpaceState_& out);
void to_wire(const SessionAnnounce& in, gen::SessionAnnounce_& out);
void to_wire(const MonitorReport& in, gen::MonitorReport_& out);
void to_wire(const ClockSync& in, gen::ClockSync_& out);
void to_wire(const OperatorCommand& in, gen::OperatorCommand_& out);
void from_wire(const gen::TaskSpaceState_& in, TaskSpaceState& out);
void from_wire(const gen::SessionAnnounce_& in, SessionAnnounce& out);
void from_wire(const gen::MonitorReport_& in, MonitorReport& out);
void from_wire(const gen::ClockSync_& in, ClockSync& out);
void from_wire(const gen::OperatorCommand_& in, OperatorCommand& out);

// The generated type support with a deserialize that never throws and never hands on a partial
// sample. fastddsgen's deserialize lets fastcdr's BadParamException (a bad encapsulation header:
// one malformed datagram) escape through take_next_sample, which ends the process, and returns
// false on a truncated payload, which Fast DDS ignores (the sample is delivered as valid data,
// its fields partly those of the previous sample). Here a payload that does not decode becomes a
// default sample (role unknown, dim 0), which check_content rejects and counts.
template <class PubSub>
class CheckedType final : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      ok = PubSub::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      ok = false;
    }
    if (!ok) *static_cast<typename PubSub::type*>(data) = typename PubSub::type{};
    return ok;
  }
};

}  // namespace teleop::transport::fastdds
