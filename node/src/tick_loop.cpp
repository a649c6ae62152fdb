// TickLoop: one node's 1 kHz loop, tick by tick (tick_loop.hpp).
#include "teleop/node/tick_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "teleop/node/compat.hpp"
#include "teleop/runtime/shutdown.hpp"

namespace teleop::node {

namespace {

using model::VecQ;
using model::VecX;

void to_vecx(const std::array<double, transport::kTaskDimMax>& a, VecX& v) noexcept {
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = a[static_cast<std::size_t>(i)];
}

void fill(std::array<double, transport::kTaskDimMax>& a, const VecX& v) noexcept {
  for (Eigen::Index i = 0; i < v.size() && i < static_cast<Eigen::Index>(a.size()); ++i)
    a[static_cast<std::size_t>(i)] = v[i];
}

GateConfig gate_config(const NodeOptions& o) {
  GateConfig gc;
  gc.hold_timeout_s = o.hold_timeout_s;
  gc.resync_speed_m_s = o.resync_speed_m_s;
  gc.hold_tracks_self = o.role == transport::Role::leader;
  return gc;
}

SupervisionOptions supervision_options(const NodeOptions& o, const sim::Scenario& sc) {
  SupervisionOptions s;
  s.apply = !o.observe_only;
  // The gate freezes the reference on a short silence (--hold-timeout, 50 ms); the supervisor's
  // peer_lost needs monitor.peer_timeout (0.25 s, as teleop_sim; at least the gate's), so a loaded
  // host's 50-100 ms stalls do not cost a full hold -> sync -> run recovery every time.
  s.peer_timeout_s = std::max(o.hold_timeout_s, sc.monitoring.peer_timeout_s);
  s.delay_uncertainty_s = o.delay_uncertainty_s;
  return s;
}

std::int64_t ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

double preroll_s(const transport::SessionAnnounce& a) noexcept { return 1.0 + a.Tbar_r + a.Tbar_s; }

TickLoop::TickLoop(const NodeOptions& o, NodeConfig& cfg, PeerLink& link, Recorder& rec, SessionClock& clock,
                   const transport::SessionAnnounce& peer_ann)
    : o_(o),
      cfg_(cfg),
      link_(link),
      rec_(rec),
      clock_(clock),
      peer_ann_(peer_ann),
      robot_(cfg.robot()),
      side_(cfg.side()),
      loop_(cfg.period_ns),
      stream_(cfg.period_ns, ns(cfg.tbar_in + o.late_margin_s), ns(o.late_margin_s)),
      gate_(gate_config(o), cfg.nx),
      sopt_(supervision_options(o, cfg.sc)),
      supervision_(cfg.sc, cfg.leader, *cfg.setup.controller_model, cfg.dt, sopt_),
      tau_cmd_(VecQ::Zero(cfg.ndof)),
      force_in_(VecX::Zero(cfg.nx)),
      rX_(VecX::Zero(cfg.nx)),
      rXdot_(VecX::Zero(cfg.nx)),
      rF_(VecX::Zero(cfg.nx)),
      peer_X_(VecX::Zero(cfg.nx)) {
  if (o.playout) playout_.emplace(cfg.tbar_in, cfg.dt, cfg.tbar_in + o.late_margin_s, cfg.nx);
  report_.role = o.role;
  report_.session_id = o.session_id;
  report_every_ = static_cast<std::uint64_t>(std::max(1.0, std::round(cfg.sc.control_rate_hz / o.monitor_rate_hz)));
  ref_.X = VecX::Zero(cfg.nx);
  ref_.Xdot = VecX::Zero(cfg.nx);
  out_.role = o.role;
  out_.session_id = o.session_id;
  out_.period_ns = cfg.period_ns;
  out_.dim = static_cast<std::uint8_t>(cfg.nx);
  loop_.set_wake_ahead_ns(static_cast<std::int64_t>(o.spin_us) * 1000);
}

Stage TickLoop::run() {
  loop_.start();
  const auto wall0 = std::chrono::steady_clock::now();
  stream_wait_deadline_ = runtime::monotonic_ns() + ns(o_.peer_timeout_s);
  Tick r = Tick::next;
  for (std::uint64_t n = 0; r == Tick::next; ++n) {
    (void)loop_.wait_next();
    r = tick(n, loop_.deadline_ns());
  }
  wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (r == Tick::no_peer)
    return fail(kExitNoPeer, std::string("no state stream from the ") + cfg_.peer_name + " within " +
                                 std::to_string(o_.peer_timeout_s) + " s (" + arrivals_said() + ")");
  return std::nullopt;
}

// What did come, so a stream that never started says whether nothing arrived or everything
// was refused (and why): the summary is not written on that path.
std::string TickLoop::arrivals_said() const {
  std::uint64_t refused = 0;
  std::string why;
  for (std::size_t i = 0; i < kStreamRejectCount; ++i) {
    const auto r = static_cast<StreamReject>(i);
    const std::uint64_t k = stream_.rejected(r);
    refused += k;
    if (k) why += std::string(why.empty() ? "" : ", ") + to_string(r) + " " + std::to_string(k);
  }
  const std::uint64_t arrived = refused + n_.accepted;
  if (arrived == 0) return "no state arrived";
  char age[64];
  // The last state popped, accepted or not (its dim is cleared each tick, its stamps are kept).
  const double newest_age_s = static_cast<double>(last_popped_.arrival_ns - last_popped_.msg.stamp_ns) * 1e-9;
  std::snprintf(age, sizeof age, "; the newest was %.3f s old on arrival", newest_age_s);
  return std::to_string(arrived) + " states arrived, " + std::to_string(n_.accepted) + " accepted" +
         (why.empty() ? "" : ", refused: " + why) + age;
}

TickLoop::Tick TickLoop::tick(std::uint64_t n, std::int64_t deadline_ns) {
  if (n == 0) first_deadline_ = deadline_ns;
  const std::int64_t now_rt = clock_.now_at(deadline_ns);  // nominal tick time on the session clock
  out_.seq = 1 + static_cast<std::uint64_t>((deadline_ns - first_deadline_) / cfg_.period_ns);
  if (cfg_.leader && !s_.have_epoch) {
    s_.epoch_ns = now_rt + ns(preroll_s(cfg_.own_ann));
    s_.have_epoch = true;
  }
  drain_arrivals(now_rt);
  poll_peer_topics(n);
  // With the playout the law sees the state due now (stamp + Tbar_in); until one is due, the
  // newest one (only in the pre-roll: the stream runs longer than Tbar before t = 0).
  if (playout_ && have_remote_ && !playout_->output(now_rt, rX_, rXdot_) && last_popped_.msg.dim != 0) {
    to_vecx(last_popped_.msg.x, rX_);
    to_vecx(last_popped_.msg.xdot, rXdot_);
  }
  if (s_.have_epoch) s_.t = static_cast<double>(now_rt - s_.epoch_ns) * 1e-9;
  start_session_if_due(now_rt);
  if (!s_.started && !s_.have_epoch && runtime::monotonic_ns() > stream_wait_deadline_) return Tick::no_peer;
  if (runtime::shutdown_requested() && !s_.shutdown_seen) {
    s_.shutdown_seen = true;
    s_.shutdown_t = s_.t;
  }
  run_steps(n, now_rt);
  if (s_.diverged) return Tick::done;
  if (s_.started && s_.t >= cfg_.sc.duration_s + cfg_.tail_s) return Tick::done;
  if (s_.shutdown_seen && (cfg_.leader || !s_.started || s_.t - s_.shutdown_t >= o_.shutdown_hold_s)) return Tick::done;
  return Tick::next;
}

void TickLoop::drain_arrivals(std::int64_t now_rt) {
  last_popped_.msg.dim = 0;
  Arrival a;
  while (link_.pop_state(a)) {
    const StreamVerdict v = stream_.accept(a.msg, a.arrival_ns);
    last_popped_ = a;
    if (!v.accepted) continue;
    ++n_.accepted;
    one_way_.add(v.age_s);
    if (v.new_stream && !cfg_.leader && !s_.have_epoch) {
      s_.epoch_ns = stream_.origin_ns() + ns(preroll_s(peer_ann_));
      s_.have_epoch = true;
    }
    if (playout_) {
      playout_->push(a.msg, a.arrival_ns);
    } else {
      to_vecx(a.msg.x, rX_);
      to_vecx(a.msg.xdot, rXdot_);
    }
    to_vecx(a.msg.force, rF_);
    have_remote_ = true;
    last_arrival_ns_ = a.arrival_ns;
    supervision_.on_peer_energy(a.msg.energy_in);
    if (s_.started) supervision_.on_peer_delay(v.age_s);  // at arrival: the late-rate and lambda inputs
    if (!s_.have_epoch) continue;
    // The instant on the session grid, as our own tk = g dt of that instant (the raw stamp differs
    // from it by rounding, or by the peer's loop phase, which made the assembler call half the
    // current-tick samples too new).
    const auto g = grid_of(a.msg.stamp_ns);
    // Not ticked yet (this tick's catch-up steps, or a later one): held until our tick g, unless
    // it is further ahead of this tick than any clock offset the stream lets through.
    const bool ahead = g >= 0 && (own_grid_ == INT64_MIN || g > own_grid_);
    if (ahead && g - grid_of(now_rt) <= kPeerFirstLead && pf_count_ < kPeerFirst) {
      peer_first_[(pf_head_ + pf_count_++) % kPeerFirst] = PeerFirst{g, a.msg};
      ++n_.peer_first_kept;
      continue;
    }
    if (ahead) ++n_.peer_first_overflow;  // offered now, so counted too new (or before the session)
    offer_peer_sample(g, a.msg);
  }
}

std::int64_t TickLoop::grid_of(std::int64_t stamp_ns) const noexcept {
  return static_cast<std::int64_t>(
      std::llround(static_cast<double>(stamp_ns - s_.epoch_ns) / static_cast<double>(cfg_.period_ns)));
}

// Delayed assembly (as teleop_sim): the peer's terms for its instant meet ours of that instant.
void TickLoop::offer_peer_sample(std::int64_t g, const transport::TaskSpaceState& m) noexcept {
  if (s_.started) {
    to_vecx(m.x, peer_X_);  // this sample's tip (rX_ is the playout's output when it runs)
    (void)supervision_.on_peer_state(static_cast<double>(g) * cfg_.dt, peer_X_, m.storage, m.storage_count);
  }
  rec_.on_peer(g, m, supervision_.record());
}

void TickLoop::offer_peer_first(std::int64_t g) noexcept {
  own_grid_ = g;
  while (pf_count_ > 0 && peer_first_[pf_head_].g <= g) {  // their instant has come
    const PeerFirst& p = peer_first_[pf_head_];
    pf_head_ = (pf_head_ + 1) % kPeerFirst;
    --pf_count_;
    offer_peer_sample(p.g, p.msg);
  }
}

void TickLoop::poll_peer_topics(std::uint64_t n) {
  if (n % 10 == 0) {
    transport::MonitorReport pr;
    if (link_.take_report(pr)) {
      supervision_.on_peer_report(pr);
      ++n_.peer_reports;
    }
  }
  if (n % 100 == 0) {  // a peer that restarted announces again; refuse its stream if incompatible
    transport::SessionAnnounce an;
    if (link_.take_announce(an)) {
      peer_compatible_ = !check_compatible(cfg_.own_ann, an);
      if (!peer_compatible_) ++n_.incompatible_announces;
    }
  }
}

void TickLoop::start_session_if_due(std::int64_t now_rt) {
  if (s_.started || !s_.have_epoch || now_rt < s_.epoch_ns - cfg_.period_ns / 2) return;
  s_.started = true;
  s_.late_start_s = s_.t;
  // Started after the session did (a restart mid-session): hold here and resync, never a
  // jump onto a peer that is elsewhere by now (measured by the fault campaign: 2.4 Nm at once).
  // 0.5 s: a host stall at start-up (100-200 ms on a loaded VM) is still a session start.
  constexpr double kLateJoinS = 0.5;
  const bool joined_late = s_.late_start_s > kLateJoinS;
  gate_.start(robot_.X(), joined_late);
  record_event(joined_late ? GateMode::hold : GateMode::run,
               joined_late ? GateCause::late_join : GateCause::session_start, 0.0);
  loop_.stats().reset();
}

// Ticks the loop had to skip (overrun) are caught up here, each a full closed-loop control
// tick with the newest peer state, so the simulated plant stays on the wall clock and the
// loop never runs open (up to 100 ticks; beyond that time is lost and counted as missed).
void TickLoop::run_steps(std::uint64_t n, std::int64_t now_rt) {
  const auto g_now = s_.have_epoch ? static_cast<std::int64_t>(std::llround(static_cast<double>(now_rt - s_.epoch_ns) /
                                                                            static_cast<double>(cfg_.period_ns)))
                                   : 0;
  const std::int64_t steps =
      s_.started ? std::clamp<std::int64_t>(g_prev_ == INT64_MIN ? 1 : g_now - g_prev_, 1, 100) : 1;
  if (s_.started) g_prev_ = g_now;
  if (steps > 1) n_.caught_up += static_cast<std::uint64_t>(steps - 1);
  for (std::int64_t k = 0; k < steps; ++k) {
    const std::int64_t g = g_now - (steps - 1 - k);
    const double tk = static_cast<double>(g) * cfg_.dt;
    robot_.measure(s_.started ? tk : 0.0);
    if (s_.started) control_step(g, tk);
    if (k == steps - 1) publish(n, now_rt);
    if (s_.started) robot_.advance(tk, cfg_.dt);
  }
}

void TickLoop::control_step(std::int64_t g, double tk) {
  HardwarePort* hw = cfg_.hw;
  GateInput in;
  in.silence_s = have_remote_ ? static_cast<double>(clock_.now_ns() - last_arrival_ns_) * 1e-9 : 1e9;
  in.peer_matched = link_.state_matched();
  in.peer_alive = peer_compatible_ && !(hw && hw->hold_requested());  // the rig asks to hold
  in.shutdown = s_.shutdown_seen && !cfg_.leader;
  in.remote_X = have_remote_ ? &rX_ : nullptr;
  in.remote_Xdot = have_remote_ ? &rXdot_ : nullptr;
  in.own_X = &robot_.X();
  in.coupling_allowed = supervision_.coupling_allowed();
  PeerStatus peer;
  peer.alive = have_remote_ && in.silence_s <= sopt_.peer_timeout_s && in.peer_matched && in.peer_alive;
  peer.synced = s_.have_epoch && peer_compatible_;
  peer.X = have_remote_ ? &rX_ : nullptr;
  const GateOutput& gout = gate_.update(in, cfg_.dt);
  if (gout.changed) {
    record_event(gout.mode, gout.cause, in.silence_s);
    supervision_.on_reference_switched();
  }
  ref_.X = gout.X_ref;
  ref_.Xdot = gout.Xdot_ref;
  const double speed = robot_.Xdot().norm();
  if (gout.mode == GateMode::resync) n_.max_speed_resync = std::max(n_.max_speed_resync, speed);
  if (gout.mode == GateMode::run) n_.max_speed_run = std::max(n_.max_speed_run, speed);
  if (gout.mode == GateMode::hold) n_.hold_time_s += cfg_.dt;
  if (supervision_.applying()) side_.law().set_lambda(supervision_.lambda(), supervision_.lambda_dot());
  const control::LawOutput& lo = side_.step(tk, robot_.q(), robot_.qdot(), ref_, cfg_.dt);
  tau_cmd_ = lo.tau;
  force_in_ = robot_.force();
  if (!cfg_.leader) force_in_ = -force_in_;  // F_in: F_h, -F_e (4.18)
  own_terms_ =
      supervision_.after_law(tk, lo, robot_.q(), robot_.qdot(), robot_.qdot_noise_std(), force_in_, peer, tau_cmd_);
  side_.law().note_applied_torque(tau_cmd_);  // what the plant gets, for the implicit step's observer
  robot_.command(tau_cmd_);
  if (g >= 0) rec_.note_own(g, robot_, lo, tau_cmd_, static_cast<int>(supervision_.mode()));
  offer_peer_first(g);
  check_divergence(tk);
}

void TickLoop::check_divergence(double tk) {
  if (robot_.healthy(cfg_.sc.divergence_limit) && tau_cmd_.allFinite()) return;
  s_.diverged = true;
  const HardwarePort* hw = cfg_.hw;
  const std::string at = " at t=" + std::to_string(tk) + " s";
  if (hw && hw->failure() != HardwareFailure::kNone)
    s_.divergence_reason = std::string("rig: ") + to_string(hw->failure()) + at +
                           (*hw->failure_detail() ? std::string(": ") + hw->failure_detail() : "");
  else
    s_.divergence_reason =
        std::string(cfg_.leader ? "teleop_leader" : "teleop_follower") + " state or torque left the bounds" + at;
}

void TickLoop::publish(std::uint64_t n, std::int64_t now_rt) {
  out_.stamp_ns = now_rt;
  fill(out_.x, robot_.X());
  fill(out_.xdot, robot_.Xdot());
  fill(out_.force, robot_.force());
  out_.storage = own_terms_;
  out_.energy_in = supervision_.energy_in();
  out_.storage_count = s_.started ? static_cast<std::uint8_t>(NodeSupervision::kTerms) : 0;
  if (s_.started) publish_lateness_.add(static_cast<double>(clock_.now_ns() - now_rt) * 1e-9);
  link_.write_state(out_);
  if (s_.started && n % report_every_ == 0) {
    report_.seq = ++n_.reports_sent;
    report_.stamp_ns = now_rt;
    supervision_.fill_report(report_);
    link_.write_report(report_);
  }
}

void TickLoop::record_event(GateMode to, GateCause cause, double silence) noexcept {
  if (n_events_ < events_.size())
    events_[n_events_++] = ModeEvent{s_.t, clock_.now_ns(), to, cause, silence};
  else
    ++n_.events_dropped;
}

}  // namespace teleop::node
