// The dashboard's operator-command writer (see command_link.hpp).
#include "command_link.hpp"

#include "teleop/transport/topics.hpp"

namespace teleop::dashboard {

namespace {

transport::ParticipantOptions options_of(const Source& s) {
  transport::ParticipantOptions po;
  po.vendor = s.vendor;
  po.domain_id = s.domain;
  po.name = "teleop_dashboard_input";
  return po;
}

}  // namespace

CommandLink::CommandLink(const Source& leader_side, const transport::TopicQos& qos)
    : participant_(options_of(leader_side)),
      writer_(participant_.make_writer<transport::OperatorCommand>(transport::topics::kOperatorCommand, qos)) {}

bool CommandLink::publish(std::uint32_t source_id, const foxglove::OperatorInput& in) {
  transport::OperatorCommand c;
  c.source_id = source_id;
  c.seq = ++seq_;
  c.stamp_ns = realtime_ns();
  c.dim = in.dim;
  c.target = in.target;
  c.engaged = in.engaged ? 1 : 0;
  return writer_.write(c);
}

}  // namespace teleop::dashboard
