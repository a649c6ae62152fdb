// teleop_dashboard --allow-input: its one writer of rt/teleop/operator/command on the leader's
// domain (the first source), which teleop_leader --input browser reads. Each command is stamped
// (CLOCK_REALTIME) and numbered here, so the leader can reject stale and replayed ones.
#pragma once

#include "capture.hpp"
#include "client_publish.hpp"
#include "teleop/transport/participant.hpp"

#include <cstdint>

namespace teleop::dashboard {

class CommandLink {
 public:
  // Joins the source's domain. Throws transport::TransportError.
  CommandLink(const Source& leader_side, const transport::TopicQos& qos);
  // source_id: the WebSocket client that sent it (the leader treats a change as a reconnect).
  bool publish(std::uint32_t source_id, const foxglove::OperatorInput& in);
  [[nodiscard]] std::uint64_t published() const noexcept { return seq_; }

 private:
  transport::Participant participant_;
  transport::Writer<transport::OperatorCommand> writer_;
  std::uint64_t seq_{0};
};

}  // namespace teleop::dashboard
