// run_node(): one node through its lifecycle stages (stages.hpp): configure -> link -> rig ->
// handshake -> clock -> run (tick_loop.hpp) -> summary (node_summary.hpp). A stage that ends
// the node returns its exit code and reason; this function only prints it.
#include <algorithm>

#include "teleop/node/node_summary.hpp"
#include "teleop/node/recorder.hpp"
#include "teleop/node/stages.hpp"
#include "teleop/node/tick_loop.hpp"
#include "teleop/runtime/realtime.hpp"
#include "teleop/runtime/shm_hygiene.hpp"
#include "teleop/runtime/shutdown.hpp"

namespace teleop::node {

namespace {

int finish(const Console& c, const StageExit& e) {
  if (!e.message.empty()) (e.code == kExitOk ? c.say(e.message) : c.err(e.message));
  return e.code;
}

RecorderOptions recorder_options(const NodeOptions& o, const NodeConfig& cfg) {
  RecorderOptions r;
  r.log_dir = o.log_dir;
  r.leader = cfg.leader;
  r.ndof = cfg.ndof;
  r.peer_dof = cfg.peer_dof;
  r.nx = cfg.nx;
  r.dt = cfg.dt;
  r.history_s = std::max(cfg.sc.delay_leader_to_follower_s, cfg.sc.delay_follower_to_leader_s) + o.late_margin_s + 1.0;
  return r;
}

// The transport's refusals of peer states (content, seq, a full ring), for a stream that never
// started: the loop's own counts do not see them.
std::string transport_rejects_said(const transport::RejectCounters& r) {
  std::string why;
  for (std::size_t i = 0; i < transport::kRejectReasonCount; ++i) {
    const auto reason = static_cast<transport::RejectReason>(i);
    if (const std::uint64_t k = r.count(reason))
      why += std::string(why.empty() ? "" : ", ") + transport::to_string(reason) + " " + std::to_string(k);
  }
  return why.empty() ? std::string("; the transport refused none")
                     : "; the transport refused " + std::to_string(r.total_rejected()) + ": " + why;
}

// The run and summary stages, once the peer is there and the clocks agree.
int run_session(const NodeOptions& o, const Console& c, NodeConfig& cfg, DdsPeerLink& link, SessionClock& clock,
                const transport::SessionAnnounce& peer_ann, const ClockSyncOutcome& clock_sync) {
  std::unique_ptr<Recorder> rec;
  try {
    rec = std::make_unique<Recorder>(cfg.sc, recorder_options(o, cfg));
  } catch (const std::exception& e) {
    return finish(c, StageExit{kExitUsage, std::string("--log: ") + e.what()});
  }
  rec->start();
  // Real-time set-up of this (the loop) thread.
  runtime::RealtimeOptions rto;
  rto.lock_memory = o.mlock;
  rto.fifo_priority = o.fifo_priority;
  rto.cpu = o.cpu;
  const runtime::RealtimeReport rtr = runtime::apply_realtime(rto);
  if (!rtr.problems.empty()) c.err("warning: " + rtr.problems);
  TickLoop loop(o, cfg, link, *rec, clock, peer_ann);
  Stage ran = loop.run();
  rec->stop();
  if (ran && ran->code == kExitNoPeer) ran->message += transport_rejects_said(link.state_rejects());
  if (ran) return finish(c, *ran);
  return finish(c, write_outputs(RunParts{o, cfg, link, clock, clock_sync, rtr, loop, *rec}, c));
}

}  // namespace

int run_node(const NodeOptions& o) {
  const Console c{o.role == transport::Role::leader ? "teleop_leader" : "teleop_follower", o.quiet};
  runtime::install_shutdown_handlers();
  // Killed Fast DDS writers leave data-sharing segments behind (DDS_NOTES): clear unused ones.
  const auto shm = runtime::remove_stale_fastdds_shm();
  if (!shm.removed.empty()) c.say("removed " + std::to_string(shm.removed.size()) + " stale Fast DDS /dev/shm file(s)");

  NodeConfig cfg;
  if (Stage s = configure(o, c, cfg)) return finish(c, *s);
  // Every stamp, arrival and event of the session is on this clock (clock_sync.hpp): the
  // follower's CLOCK_REALTIME, and the leader's corrected by --clock-sync.
  SessionClock clock;
  clock.set_shift_ns(static_cast<std::int64_t>(std::llround(o.clock_shift_ms * 1e6)));
  clock.set_drift_ppm(o.clock_drift_ppm);
  runtime::set_inherited_priority_for_helper_threads(o.fifo_priority);  // DDS threads: FIFO below the loop
  std::unique_ptr<DdsPeerLink> link;
  if (Stage s = open_link(o, cfg, clock, link)) return finish(c, *s);
  if (Stage s = start_hardware(c, cfg)) return finish(c, *s);
  transport::SessionAnnounce peer_ann{};
  if (Stage s = handshake(o, c, cfg, *link, peer_ann)) return finish(c, *s);
  ClockSyncOutcome clock_sync;
  if (Stage s = sync_clock(o, c, cfg, *link, clock, clock_sync)) return finish(c, *s);
  return run_session(o, c, cfg, *link, clock, peer_ann, clock_sync);
}

}  // namespace teleop::node
