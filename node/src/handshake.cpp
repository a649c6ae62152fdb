// The link stages: DDS endpoints, the rig started, the handshake with the peer, and the
// leader's clock synchronisation (docs/nodes.md, "Session start").
#include <chrono>
#include <cstdio>
#include <thread>

#include "teleop/node/compat.hpp"
#include "teleop/node/stages.hpp"
#include "teleop/runtime/shutdown.hpp"

namespace teleop::node {

namespace {

using Steady = std::chrono::steady_clock;

// Refusing an incompatible peer: keep our announce up until the peer's reader has matched it
// (discovery is asymmetric across vendors: we may have its announce long before it has ours),
// then a little longer for the reliable delivery, so the peer can see it and refuse too.
// The announce is re-written every 100 ms meanwhile: a fresh sample goes out as soon as the
// peer has matched our writer, instead of waiting for the next reliable heartbeat.
void linger_for_refusal(DdsPeerLink& link, const transport::SessionAnnounce& own) {
  const auto linger_end = Steady::now() + std::chrono::seconds(10);
  auto matched_at = Steady::time_point::max();
  while (Steady::now() < linger_end && !runtime::shutdown_requested()) {
    const auto now = Steady::now();
    if (link.announce_matched() && matched_at == Steady::time_point::max()) matched_at = now;
    if (now - matched_at > std::chrono::seconds(3)) break;
    (void)link.write_announce(own);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

}  // namespace

Stage open_link(const NodeOptions& o, const NodeConfig& cfg, SessionClock& clock, std::unique_ptr<DdsPeerLink>& link) {
  DdsLinkOptions lo;
  lo.vendor = cfg.vendor;
  lo.domain = o.domain;
  lo.name = cfg.leader ? "teleop_leader" : "teleop_follower";
  lo.role = o.role;
  lo.task_dim = static_cast<std::uint8_t>(cfg.nx);
  lo.max_abs = o.max_abs;
  lo.state_qos = cfg.state_qos;
  lo.announce_qos = cfg.announce_qos;
  lo.monitor_qos = cfg.monitor_qos;
  lo.clock_qos = cfg.clock_qos;
  try {
    link = std::make_unique<DdsPeerLink>(lo, clock);
  } catch (const transport::TransportError& e) {
    return fail(kExitTransport, std::string("transport: ") + e.what());
  }
  return std::nullopt;
}

Stage start_hardware(const Console& c, const NodeConfig& cfg) {
  if (!cfg.hw) return std::nullopt;
  std::string why;
  bool ok = false;
  try {
    ok = cfg.hw->start(5.0, why);
  } catch (const std::exception& e) {
    why = e.what();
  }
  if (!ok) return fail(kExitUnavailable, "--plant hardware not available: " + why);
  c.say("pneumatic board ready, motion capture fresh");
  return std::nullopt;
}

Stage handshake(const NodeOptions& o, const Console& c, NodeConfig& cfg, DdsPeerLink& link,
                transport::SessionAnnounce& peer_ann) {
  bool announced = link.write_announce(cfg.own_ann);
  if (!announced) c.err("warning: first announce write failed (written again until it goes out)");
  c.say(std::string("on ") + o.dds + " domain " + std::to_string(o.domain) + ", scenario " + cfg.sc.name + " (" +
        model_pair(cfg.sc) + "), waiting for the " + cfg.peer_name);
  bool have_ann = false;
  const auto wait_until = Steady::now() + std::chrono::duration<double>(o.peer_timeout_s);
  for (;;) {
    if (runtime::shutdown_requested()) return StageExit{kExitOk, "shutdown before the session started"};
    transport::SessionAnnounce a;
    if (link.take_announce(a)) {
      if (auto mm = check_compatible(cfg.own_ann, a)) {
        c.err(std::string("refused ") + cfg.peer_name + ": incompatible session: " + mm->message());
        linger_for_refusal(link, cfg.own_ann);
        return StageExit{kExitIncompatible, ""};
      }
      peer_ann = a;
      have_ann = true;
    }
    const bool matched = link.state_matched();
    const bool got_state = !cfg.leader || link.pending_states() > 0;
    if (have_ann && matched && got_state) break;
    cfg.robot().measure(0.0);  // hardware: heartbeats keep the board's watchdog (200 ms) quiet
    if (Steady::now() > wait_until) {
      const char* missing = !have_ann ? "no announce" : !matched ? "state topic not matched" : "no state sample";
      return fail(kExitNoPeer, std::string("no compatible ") + cfg.peer_name + " within " +
                                   std::to_string(o.peer_timeout_s) + " s (" + missing + ")");
    }
    if (!announced) announced = link.write_announce(cfg.own_ann);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  c.say(std::string(cfg.peer_name) + " compatible (" + model_pair(cfg.sc) + ", lambda " +
        std::to_string(cfg.sc.gains.lambda) + ")");
  return std::nullopt;
}

Stage sync_clock(const NodeOptions& o, const Console& c, const NodeConfig& cfg, DdsPeerLink& link, SessionClock& clock,
                 ClockSyncOutcome& out) {
  if (!cfg.leader && o.clock_sync)
    c.say("--clock-sync is the leader's: the follower's clock is the session's (it answers)");
  if (!cfg.leader || !o.clock_sync) return std::nullopt;
  try {
    out.probe = probe_clock_offset(link.participant(), cfg.clock_qos, clock, o.clock_sync_exchanges, 50.0, 5.0);
  } catch (const transport::TransportError& e) {
    return fail(kExitTransport, std::string("--clock-sync: transport: ") + e.what());
  }
  if (!out.probe.estimate)
    return fail(kExitNoPeer,
                "--clock-sync: no clock estimate from the follower (" + std::to_string(out.probe.replies) +
                    " replies to " + std::to_string(out.probe.requests) +
                    " requests; a relay between them needs a 'clock' link in its profile, deploy/profiles/)");
  clock.set_offset_ns(out.probe.estimate->offset_ns);
  // The follower's states that came meanwhile were stamped on the uncorrected clock (and the
  // ring overflowed while nobody popped): discarded, not counted as rejects of the session.
  out.discarded = link.discard_states();
  char line[160];
  std::snprintf(line, sizeof line, "clock offset to the follower %+.3f ms +- %.3f ms (%zu of %llu exchanges)",
                static_cast<double>(out.probe.estimate->offset_ns) * 1e-6, out.probe.estimate->uncertainty_s * 1e3,
                out.probe.estimate->samples, static_cast<unsigned long long>(out.probe.requests));
  c.say(line);
  return std::nullopt;
}

}  // namespace teleop::node
