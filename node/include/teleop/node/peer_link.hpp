// What a node's tick loop exchanges with its peer, behind one small interface: the peer's
// states (stamped with their arrival on the session clock), its announces and monitor reports,
// and this node's own state and report going out. DdsPeerLink is the wiring over DDS; a test
// gives the loop a fake link, without DDS or processes.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "teleop/node/clock_sync.hpp"
#include "teleop/transport/messages.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/qos.hpp"
#include "teleop/transport/spsc_ring.hpp"

namespace teleop::node {

// One peer state as it arrived: the sample and the session clock on the receiving thread
// (the transport's reader stamps it there).
using Arrival = transport::Sample<transport::TaskSpaceState>;

// Every method is called from the 1 kHz loop: none may block, allocate or throw.
class PeerLink {
 public:
  virtual ~PeerLink() = default;
  // Oldest peer state not yet taken (arrival order); false when none.
  [[nodiscard]] virtual bool pop_state(Arrival& out) noexcept = 0;
  // Whether a peer's state writer is matched (discovery; false after it is gone).
  [[nodiscard]] virtual bool state_matched() const noexcept = 0;
  // Newest announce / monitor report since the last call; false when none.
  [[nodiscard]] virtual bool take_announce(transport::SessionAnnounce& out) noexcept = 0;
  [[nodiscard]] virtual bool take_report(transport::MonitorReport& out) noexcept = 0;
  virtual void write_state(const transport::TaskSpaceState& s) noexcept = 0;
  virtual void write_report(const transport::MonitorReport& r) noexcept = 0;
};

struct DdsLinkOptions {
  transport::Vendor vendor = transport::Vendor::fastdds;
  int domain = 0;
  std::string name;  // participant name (the executable)
  transport::Role role = transport::Role::unknown;
  std::uint8_t task_dim = 0;
  double max_abs = 100.0;
  transport::TopicQos state_qos, announce_qos, monitor_qos, clock_qos;
};

// The node's DDS side: one participant, the three topics both ways, and (follower) the clock
// server a --clock-sync leader asks. DDS threads only push into a lock-free ring; the loop pops.
class DdsPeerLink final : public PeerLink {
 public:
  // Throws transport::TransportError with the vendor's reason.
  DdsPeerLink(const DdsLinkOptions& o, SessionClock& clock);

  [[nodiscard]] bool pop_state(Arrival& out) noexcept override { return state_reader_->try_take(out); }
  [[nodiscard]] bool state_matched() const noexcept override { return state_reader_->matched() > 0; }
  [[nodiscard]] bool take_announce(transport::SessionAnnounce& out) noexcept override {
    return announce_reader_->take_latest(out);
  }
  [[nodiscard]] bool take_report(transport::MonitorReport& out) noexcept override {
    return monitor_reader_->take_latest(out);
  }
  void write_state(const transport::TaskSpaceState& s) noexcept override { (void)state_writer_->write(s); }
  void write_report(const transport::MonitorReport& r) noexcept override { (void)monitor_writer_->write(r); }

  // Handshake side (not the loop).
  [[nodiscard]] bool write_announce(const transport::SessionAnnounce& a) noexcept { return announce_writer_->write(a); }
  [[nodiscard]] bool announce_matched() const noexcept { return announce_writer_->matched() > 0; }
  [[nodiscard]] std::size_t pending_states() const noexcept { return state_reader_->pending(); }
  // Drops what arrived so far (states stamped before a clock correction); returns how many,
  // the ring's overflows included (which then no longer count as the session's queue_full).
  std::uint64_t discard_states() noexcept;

  [[nodiscard]] transport::Participant& participant() noexcept { return *part_; }
  [[nodiscard]] const transport::RejectCounters& state_rejects() const noexcept { return state_reader_->rejects(); }
  // The state reader's queue_full count when the session's states began (discard_states).
  [[nodiscard]] std::uint64_t queue_full_before_session() const noexcept { return queue_full_before_; }
  [[nodiscard]] const ClockServer* clock_server() const noexcept { return clock_server_ ? &*clock_server_ : nullptr; }

 private:
  // A second of peer states at 1 kHz: a stalled loop catches up instead of losing the stream.
  static constexpr std::size_t kStateDepth = 1024;
  std::uint64_t queue_full_before_ = 0;
  std::optional<transport::Participant> part_;
  std::optional<transport::Reader<transport::TaskSpaceState, kStateDepth>> state_reader_;
  std::optional<transport::Writer<transport::TaskSpaceState>> state_writer_;
  std::optional<transport::Reader<transport::SessionAnnounce>> announce_reader_;
  std::optional<transport::Writer<transport::SessionAnnounce>> announce_writer_;
  std::optional<transport::Reader<transport::MonitorReport>> monitor_reader_;
  std::optional<transport::Writer<transport::MonitorReport>> monitor_writer_;
  std::optional<ClockServer> clock_server_;
};

}  // namespace teleop::node
