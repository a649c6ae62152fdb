// node_summary(): the node's summary.json, block by block.
#include "teleop/node/node_summary.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "teleop/sim/plots.hpp"

namespace teleop::node {

namespace {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json histogram(const delay::Histogram& h) {
  return {{"count", h.count()},
          {"p50", finite_or_null(h.percentile(0.5))},
          {"p99", finite_or_null(h.percentile(0.99))},
          {"max", finite_or_null(h.max())}};
}

// Every reason a peer state was refused (validation, stream checks, the loop's full ring) and the total.
json rejects(const RunParts& p) {
  json rej;
  std::uint64_t total = 0;
  const transport::RejectCounters& rc = p.link.state_rejects();
  for (std::size_t i = 0; i < transport::kRejectReasonCount; ++i) {
    const auto r = static_cast<transport::RejectReason>(i);
    rej[transport::to_string(r)] = rc.count(r);
    total += rc.count(r);
  }
  for (std::size_t i = 0; i < kStreamRejectCount; ++i) {
    const auto r = static_cast<StreamReject>(i);
    rej[to_string(r)] = rej.value(to_string(r), std::uint64_t{0}) + p.loop.stream().rejected(r);
    total += p.loop.stream().rejected(r);
  }
  // The ring's overflows while the handshake kept the loop from taking any are not the session's.
  const std::uint64_t before = p.link.queue_full_before_session();
  rej["queue_full"] = rej.value("queue_full", std::uint64_t{0}) - before;
  total -= before;
  rej["total"] = total;
  return rej;
}

json loop_block(const RunParts& p) {
  const runtime::LoopStats& ls = p.loop.loop_stats();
  const double ticks = static_cast<double>(ls.count() + ls.missed());
  return {
      {"rate_hz", p.cfg.sc.control_rate_hz},
      {"ticks", ls.count()},
      {"jitter_us",
       {{"p50", ls.percentile_us(0.5)}, {"p99", ls.percentile_us(0.99)}, {"max", ls.max_us()}, {"mean", ls.mean_us()}}},
      {"missed_deadlines", ls.missed()},
      {"overruns", ls.overruns()},
      {"caught_up_ticks", p.loop.counts().caught_up},
      {"missed_fraction", ls.count() ? static_cast<double>(ls.missed()) / ticks : 0.0}};
}

json playout_block(const RunParts& p) {
  const auto& playout = p.loop.playout();
  if (!playout) return nullptr;
  const delay::PlayoutCounters& pc = playout->counters();
  return {{"tbar_s", playout->tbar_s()},
          {"received", pc.received},
          {"late", pc.late},
          {"discarded_late", pc.discarded_late},
          {"fresh", pc.fresh},
          {"held", pc.held},
          {"effective_delay_s", histogram(playout->effective_delay())}};
}

json clock_block(const RunParts& p) {
  json c = {{"sync", p.cfg.leader && p.o.clock_sync},
            {"shift_s", static_cast<double>(p.clock.shift_ns()) * 1e-9},
            {"offset_s", static_cast<double>(p.clock.offset_ns()) * 1e-9}};
  if (p.link.clock_server()) c["answered"] = p.link.clock_server()->answered();
  const ClockProbeResult& probe = p.clock_sync.probe;
  if (probe.estimate) {
    c["uncertainty_s"] = probe.estimate->uncertainty_s;
    c["round_trip_s"] = probe.estimate->round_trip_s;
    c["exchanges"] = {{"requests", probe.requests},
                      {"replies", probe.replies},
                      {"rejected", probe.rejected},
                      {"in_window", probe.estimate->samples}};
    c["states_discarded_before_sync"] = p.clock_sync.discarded;
  }
  return c;
}

json modes_block(const RunParts& p, std::uint64_t& holds, std::uint64_t& resyncs) {
  json ev = json::array();
  holds = resyncs = 0;
  for (std::size_t i = 0; i < p.loop.event_count(); ++i) {
    const ModeEvent& e = p.loop.events()[i];
    holds += e.to == GateMode::hold ? 1 : 0;
    resyncs += e.to == GateMode::resync ? 1 : 0;
    ev.push_back({{"t_s", e.t_s},
                  {"realtime_ns", e.rt_ns},
                  {"to", to_string(e.to)},
                  {"cause", to_string(e.cause)},
                  {"silence_ms", e.silence_s * 1e3}});
  }
  return ev;
}

json one_way_block(const RunParts& p) {
  const delay::Histogram& h = p.loop.one_way();
  json j = histogram(h);
  j["mean"] = finite_or_null(h.count() ? h.mean() : NAN);
  j["min"] = finite_or_null(h.min());
  j["configured_s"] = p.cfg.tbar_in;
  return j;
}

json hardware_block(const HardwarePort& hw) {
  const bridge::HardwareStatus& hs = hw.status();
  json h = {{"link_ready", hs.link == bridge::LinkState::kReady},
            {"fault_bits", hs.fault_bits},
            {"duty_frames_sent", hs.duty_frames_sent},
            {"mocap_latency_s", hs.mocap_latency_s},
            {"estimate_rejected_frames", hw.estimate().rejected},
            {"estimate_jump_frames", hw.estimate().jumps},
            {"estimate_implausible", hw.estimate().implausible},
            {"failure", to_string(hw.failure())},
            {"failure_detail", hw.failure_detail()}};
  // Every count of the serial line and the motion-capture stream, with what it counts out of.
  const bridge::LinkStats& ls = hw.link_stats();
  const bridge::LinkTelemetry& tm = hw.telemetry();
  h["serial"] = {{"frames_received", ls.frames_rx},
                 {"crc_errors", ls.crc_errors},
                 {"framing_errors", ls.framing_errors},
                 {"parse_errors", ls.parse_errors},
                 {"nacks", ls.nacks},
                 {"hellos", ls.hellos},
                 {"unexpected_resets", ls.unexpected_resets},
                 {"unplugs", ls.unplugs},
                 {"write_timeouts", ls.write_timeouts},
                 {"board_crc_errors", tm.board_crc_errors},
                 {"board_frame_errors", tm.board_frame_errors},
                 {"board_reset_cause", hw.hello() ? hw.hello()->reset_cause : 0}};
  const bridge::NatNetStats& ns = hw.mocap_stats();
  h["mocap"] = {{"packets", ns.packets},
                {"frames", ns.frames},
                {"parse_errors", ns.parse_errors},
                {"frame_gaps", ns.frame_gaps},
                {"rehandshakes", ns.rehandshakes},
                {"version_changes", ns.version_changes},
                {"stream_version", hw.mocap_version()}};
  return h;
}

json input_block(const RunParts& p) {
  const input::CommandShaper& cs = p.cfg.device_op->shaper();
  return {{"device", p.o.input},
          {"samples", p.cfg.device_op->samples()},
          {"connects", p.cfg.device_reader->connects()},
          {"engagements", cs.engagements()},
          {"losses", cs.losses()},
          {"engaged_s", cs.engaged_s()},
          {"silence_timeout_s", cs.config().silence_timeout_s},
          {"final_state", input::to_string(cs.state())}};
}

json node_block(const RunParts& p) {
  const SessionState& s = p.loop.session();
  const LoopCounts& n = p.loop.counts();
  const RowCounts rows = p.rec.counts();
  std::uint64_t holds = 0, resyncs = 0;
  json modes = modes_block(p, holds, resyncs);
  return {
      {"role", transport::role_name(p.o.role)},
      {"dds", p.o.dds},
      {"domain", p.o.domain},
      {"session_id", p.o.session_id},
      {"session",
       {{"epoch_realtime_ns", s.epoch_ns},
        {"preroll_s", preroll_s(p.cfg.own_ann)},
        {"late_start_ms", s.late_start_s * 1e3},
        {"started", s.started},
        {"end_t_s", s.t},
        {"tail_s", p.cfg.tail_s}}},
      {"loop", loop_block(p)},
      {"realtime",
       {{"fifo", p.realtime.fifo},
        {"mlock", p.realtime.memory_locked},
        {"pinned", p.realtime.pinned},
        {"timer_slack_1ns", p.realtime.timer_slack_set},
        {"problems", p.realtime.problems}}},
      {"rejects", rejects(p)},
      {"accepted", n.accepted},
      {"peer_streams", p.loop.stream().streams()},
      {"incompatible_announces", n.incompatible_announces},
      {"one_way_delay_s", one_way_block(p)},
      {"publish_lateness_s", histogram(p.loop.publish_lateness())},
      {"holds", holds},
      {"resyncs", resyncs},
      {"hold_time_s", n.hold_time_s},
      {"max_tip_speed_m_s", {{"run", n.max_speed_run}, {"resync", n.max_speed_resync}}},
      {"resync_speed_limit_m_s", p.o.resync_speed_m_s},
      {"hold_timeout_s", p.o.hold_timeout_s},
      {"mode_changes", modes},
      {"mode_changes_dropped", n.events_dropped},
      {"rows", {{"written", rows.written}, {"unassembled", rows.unassembled}, {"dropped", rows.dropped}}},
      // Peer samples that came before our tick of their instant: held, then offered to the
      // assembler and the rows; still held when the session ended; more than 64 ticks ahead.
      {"peer_first",
       {{"kept", n.peer_first_kept},
        {"pending_at_end", p.loop.peer_first_pending()},
        {"overflow", n.peer_first_overflow}}},
      {"supervisor", p.loop.supervision().applying()
                         ? "core/monitor Supervisor (applied: hold and re-coupling through the HoldGate's reference, "
                           "leader damping, lambda scheduler)"
                         : "core/monitor Supervisor observing only (--observe-only); HoldGate hold/resync"},
      {"monitor_reports", {{"sent", n.reports_sent}, {"peer_received", n.peer_reports}}},
      {"playout", playout_block(p)},
      {"clock", clock_block(p)},
  };
}

}  // namespace

json node_summary(const RunParts& p) {
  const SessionState& s = p.loop.session();
  const sim::Scenario& sc = p.cfg.sc;
  json j = p.rec.finish(std::clamp(s.t, 0.0, sc.duration_s), p.loop.wall_s(), s.diverged, s.divergence_reason);
  j["lambda_T_bar"] = sc.gains.lambda * (sc.delay_leader_to_follower_s + sc.delay_follower_to_leader_s);
  j["monitor"] = p.loop.supervision().summary(transport::role_name(p.o.role));
  if (p.cfg.device_op != nullptr) j["input"] = input_block(p);
  j["node"] = node_block(p);
  if (p.cfg.hw) j["node"]["hardware"] = hardware_block(*p.cfg.hw);
  return j;
}

StageExit write_outputs(const RunParts& p, const Console& c) {
  const json j = node_summary(p);
  const SessionState& s = p.loop.session();
  std::string output_error;  // a log folder that could not be written (disk full) is an error, never silent
  const std::string& dir = p.o.log_dir;
  if (!dir.empty()) {
    {
      std::ofstream f(dir + "/summary.json");
      f << j.dump(2) << "\n";
      f.close();
      if (!f) output_error = dir + "/summary.json: write failed (" + std::strerror(errno) + ")";
    }
    if (s.diverged) p.rec.write_own_history(dir + "/divergence.csv");
    const std::string e = p.rec.close_log();
    if (!e.empty() && output_error.empty()) output_error = "log: " + e;
    if (p.o.plots && p.cfg.sc.output.plots && !p.rec.header().empty())
      (void)sim::write_plots(dir, p.rec.header(), p.cfg.sc);
  }
  c.say("session " + std::string(s.started ? "ended" : "never started") + ": sync error rms " +
        std::to_string(j["sync_error_m"]["rms"].get<double>()) + " m, loop jitter p99 " +
        std::to_string(p.loop.loop_stats().percentile_us(0.99)) + " us, rejects " +
        std::to_string(j["node"]["rejects"]["total"].get<std::uint64_t>()) + ", holds " +
        std::to_string(j["node"]["holds"].get<std::uint64_t>()) + (dir.empty() ? "" : ", written to " + dir));
  if (s.diverged) return StageExit{kExitDiverged, s.divergence_reason};
  if (!output_error.empty()) return StageExit{kExitOutput, output_error};
  return StageExit{kExitOk, ""};
}

}  // namespace teleop::node
