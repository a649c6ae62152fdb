// DdsPeerLink: the node's participant and its six endpoints, as run_node used to open them.
#include "teleop/node/peer_link.hpp"

#include "teleop/transport/topics.hpp"

namespace teleop::node {

namespace {

transport::ReaderOptions from_peer(transport::Role peer) {
  transport::ReaderOptions r;
  r.rules.expected_role = peer;
  r.rules.check_seq = false;  // per-stream sequence checks are the node's (stream.hpp): a restarted peer
  return r;
}

}  // namespace

DdsPeerLink::DdsPeerLink(const DdsLinkOptions& o, SessionClock& clock) {
  using transport::Role;
  const Role peer = o.role == Role::leader ? Role::follower : Role::leader;
  transport::ParticipantOptions po;
  po.vendor = o.vendor;
  po.domain_id = o.domain;
  po.name = o.name;
  part_.emplace(po);
  transport::ReaderOptions rs = from_peer(peer);
  rs.rules.expected_dim = o.task_dim;
  rs.rules.max_abs = o.max_abs;
  // Arrivals on the session clock, stamped on the listener thread.
  rs.arrival_clock = transport::ArrivalClock{
      [](const void* c) noexcept { return static_cast<const SessionClock*>(c)->now_ns(); }, &clock};
  state_reader_.emplace(
      part_->make_reader<transport::TaskSpaceState, kStateDepth>(transport::topics::state(peer), o.state_qos, rs));
  state_writer_.emplace(part_->make_writer<transport::TaskSpaceState>(transport::topics::state(o.role), o.state_qos));
  announce_reader_.emplace(part_->make_reader<transport::SessionAnnounce>(transport::topics::announce(peer),
                                                                          o.announce_qos, from_peer(peer)));
  announce_writer_.emplace(
      part_->make_writer<transport::SessionAnnounce>(transport::topics::announce(o.role), o.announce_qos));
  monitor_reader_.emplace(
      part_->make_reader<transport::MonitorReport>(transport::topics::monitor(peer), o.monitor_qos, from_peer(peer)));
  monitor_writer_.emplace(
      part_->make_writer<transport::MonitorReport>(transport::topics::monitor(o.role), o.monitor_qos));
  if (o.role == Role::follower)
    clock_server_.emplace(*part_, o.clock_qos, clock);  // a --clock-sync leader asks; costs nothing otherwise
}

std::uint64_t DdsPeerLink::discard_states() noexcept {
  std::uint64_t n = 0;
  Arrival stale;
  while (state_reader_->try_take(stale)) ++n;
  const std::uint64_t full = state_reader_->rejects().count(transport::RejectReason::queue_full);
  n += full - queue_full_before_;
  queue_full_before_ = full;
  return n;
}

}  // namespace teleop::node
