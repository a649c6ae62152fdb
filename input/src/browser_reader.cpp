#include "teleop/input/browser_reader.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "teleop/transport/topics.hpp"

namespace teleop::input {

BrowserReader::BrowserReader(ReaderOptions o, BrowserLink browser, int task_dim)
    : DeviceReader(std::move(o)), link_(std::move(browser)) {
  const BrowserLink& link = link_;
  transport::ReaderOptions ro;
  ro.rules.expected_dim = static_cast<std::uint8_t>(task_dim);
  ro.rules.max_abs = link.max_abs_m;
  ro.rules.check_seq = true;  // a replayed or reordered command is old_seq / duplicate_seq
  ro.queue = false;           // the slot is the hand-off, not the reader's ring
  try {
    transport::ParticipantOptions po;
    po.vendor = link.vendor;
    po.domain_id = link.domain;
    po.name = "teleop_leader_browser_input";
    participant_.emplace(po);
    reader_.emplace(participant_->make_reader<transport::OperatorCommand>(
        transport::topics::kOperatorCommand, link.qos, ro,
        [this](const transport::OperatorCommand& c) { on_command(c); }));
  } catch (const transport::TransportError& e) {
    throw std::runtime_error(e.what());
  }
}

BrowserReader::~BrowserReader() {
  // The reader (declared after the participant) goes first when the members are destroyed,
  // before the slot of the base class: no callback outlives what it writes to.
  namespace tp = transport;
  const tp::RejectCounters& rejects = reader_->rejects();
  std::fprintf(stderr,
               "teleop_leader: input browser: %llu commands accepted; rejected: %llu stale, %llu non_finite, "
               "%llu bad_dimension, %llu out_of_range, %llu old_seq, %llu duplicate_seq\n",
               static_cast<unsigned long long>(accepted()), static_cast<unsigned long long>(stale()),
               static_cast<unsigned long long>(rejects.count(tp::RejectReason::non_finite)),
               static_cast<unsigned long long>(rejects.count(tp::RejectReason::bad_dimension)),
               static_cast<unsigned long long>(rejects.count(tp::RejectReason::out_of_range)),
               static_cast<unsigned long long>(rejects.count(tp::RejectReason::old_seq)),
               static_cast<unsigned long long>(rejects.count(tp::RejectReason::duplicate_seq)));
}

void BrowserReader::on_command(const transport::OperatorCommand& c) noexcept {
  // Stamped at the dashboard on CLOCK_REALTIME: on one host exact, on two as good as their sync.
  const double age_s = 1e-9 * static_cast<double>(transport::realtime_ns() - c.stamp_ns);
  if (!(std::fabs(age_s) <= link_.max_age_s)) {
    stale_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // Another page (or the same after a reload) is a new connection: the shaper holds and
  // waits for a release before it engages again.
  if (!have_source_ || c.source_id != source_id_) {
    have_source_ = true;
    source_id_ = c.source_id;
    note_connect();
    std::fprintf(stderr, "teleop_leader: input browser: commands from dashboard client %u\n", c.source_id);
  }
  DeviceSample s;
  s.connected = true;
  s.buttons = c.engaged != 0 ? 1u : 0u;
  for (int i = 0; i < kMaxPosition; ++i) s.position[i] = c.target[static_cast<std::size_t>(i)];
  s.events = accepted_.fetch_add(1, std::memory_order_relaxed) + 1;
  publish(s);
}

}  // namespace teleop::input
