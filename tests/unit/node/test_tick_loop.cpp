// The node's run stage without DDS or processes: a follower's TickLoop, configured from a seed
// scenario by the configure stage, against a fake leader link that streams a fixed tip on the
// leader's tick grid with the scenario's delay, and goes silent for a stated stretch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "teleop/node/compat.hpp"
#include "teleop/node/recorder.hpp"
#include "teleop/node/stages.hpp"
#include "teleop/node/tick_loop.hpp"
#include "teleop/runtime/periodic_loop.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace tn = teleop::node;
using teleop::model::VecX;
using teleop::transport::Role;

namespace {

// A leader as the follower's loop sees it: the stream starts at construction (seq 1), sample k
// is stamped origin + (k - 1) period and arrives delay_s later; stamps in [silent_from,
// silent_to) (session time) are never delivered. Only what the loop calls; nothing allocates.
class FakeLeader final : public tn::PeerLink {
 public:
  FakeLeader(const tn::SessionClock& clock, const VecX& X, double delay_s, std::int64_t period_ns, double preroll_s,
             double duration_s)
      : clock_(clock), X_(X), delay_ns_(ns(delay_s)), period_ns_(period_ns) {
    origin_ns_ = clock.now_ns();
    epoch_ns_ = origin_ns_ + ns(preroll_s);
    end_ns_ = epoch_ns_ + ns(duration_s) - period_ns / 2;
  }
  void silence(double from_s, double to_s) {
    silent_from_ns_ = epoch_ns_ + ns(from_s), silent_to_ns_ = epoch_ns_ + ns(to_s);
  }

  bool pop_state(tn::Arrival& out) noexcept override {
    const std::int64_t now = clock_.now_ns();
    for (;;) {
      const std::int64_t stamp = origin_ns_ + static_cast<std::int64_t>(next_seq_ - 1) * period_ns_;
      if (stamp + delay_ns_ > now) return false;
      const std::uint64_t seq = next_seq_++;
      if (stamp >= silent_from_ns_ && stamp < silent_to_ns_) continue;
      out.msg = teleop::transport::TaskSpaceState{};
      out.msg.role = Role::leader;
      out.msg.seq = seq;
      out.msg.stamp_ns = stamp;
      out.msg.period_ns = period_ns_;
      out.msg.dim = static_cast<std::uint8_t>(X_.size());
      for (Eigen::Index i = 0; i < X_.size(); ++i) out.msg.x[static_cast<std::size_t>(i)] = X_[i];
      out.msg.storage_count = storage_count_;  // zero terms: a leader at rest with its monitors on
      out.arrival_ns = stamp + delay_ns_;
      if (stamp >= epoch_ns_ && stamp < end_ns_) ++delivered_in_session_;
      return true;
    }
  }
  bool state_matched() const noexcept override { return true; }
  bool take_announce(teleop::transport::SessionAnnounce&) noexcept override { return false; }
  bool take_report(teleop::transport::MonitorReport&) noexcept override { return false; }
  void write_state(const teleop::transport::TaskSpaceState& s) noexcept override {
    if (written_ > 0 && s.seq <= last_seq_) ++seq_backwards_;
    if (written_ > 0 && s.seq > last_seq_ + 1) seq_skipped_ += s.seq - last_seq_ - 1;
    last_seq_ = s.seq;
    ++written_;
    if (s.storage_count > 0) ++written_in_session_;
  }
  void write_report(const teleop::transport::MonitorReport&) noexcept override { ++reports_; }

  std::uint8_t storage_count_ = 0;
  std::uint64_t delivered_in_session_ = 0, written_ = 0, written_in_session_ = 0, reports_ = 0;
  std::uint64_t seq_backwards_ = 0, seq_skipped_ = 0;

 private:
  static std::int64_t ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
  const tn::SessionClock& clock_;
  VecX X_;
  std::int64_t delay_ns_, period_ns_, origin_ns_ = 0, epoch_ns_ = 0, end_ns_ = 0;
  std::int64_t silent_from_ns_ = INT64_MAX, silent_to_ns_ = INT64_MAX;
  std::uint64_t next_seq_ = 1, last_seq_ = 0;
};

struct Follower {
  tn::NodeOptions o;
  tn::NodeConfig cfg;
  tn::SessionClock clock;
  teleop::transport::SessionAnnounce peer_ann{};
  explicit Follower(double duration_s) {
    o.role = Role::follower;
    o.config = TELEOP_SOURCE_DIR "/sim/scenarios/planar_rtsbt_exp.yaml";
    o.duration_s = duration_s;
    o.quiet = true;
    const tn::Console c{"teleop_follower", true};
    const tn::Stage s = tn::configure(o, c, cfg);
    if (s) ADD_FAILURE() << "configure: " << s->message;
    peer_ann = tn::make_announce(cfg.sc, Role::leader, 0, cfg.nx);
    cfg.robot().measure(0.0);
  }
  tn::RecorderOptions recorder() const {
    tn::RecorderOptions r;
    r.nx = cfg.nx, r.ndof = cfg.ndof, r.peer_dof = cfg.peer_dof, r.dt = cfg.dt;
    r.history_s = cfg.tbar_in + o.late_margin_s + 1.0;
    return r;
  }
};

struct Ran {
  tn::TickLoop::Tick r = tn::TickLoop::Tick::next;
  std::uint64_t allocations = 0, ticks = 0, missed = 0;
};

// Ticks on absolute deadlines until the session ends, counting what each tick after the first
// allocates (the first may size what it keeps).
Ran run_to_end(tn::TickLoop& loop, std::int64_t period_ns) {
  teleop::runtime::PeriodicLoop pl(period_ns);
  pl.start();
  Ran out;
  for (std::uint64_t n = 0; out.r == tn::TickLoop::Tick::next && n < 10000; ++n) {
    (void)pl.wait_next();
    const teleop::testing::AllocationScope scope;
    out.r = loop.tick(n, pl.deadline_ns());
    out.allocations += n > 0 ? scope.count() : 0;
    ++out.ticks;
  }
  out.missed = pl.stats().missed();
  return out;
}

}  // namespace

TEST(TickLoop, ConfigureStageNamesTheFileAndFieldOfABadOverride) {
  tn::NodeOptions o;
  o.role = Role::follower;
  o.config = TELEOP_SOURCE_DIR "/sim/scenarios/planar_rtsbt_exp.yaml";
  o.sets = {"control_rate_hz=-5"};
  tn::NodeConfig cfg;
  const tn::Stage s = tn::configure(o, tn::Console{"teleop_follower", true}, cfg);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->code, tn::kExitUsage);
  EXPECT_NE(s->message.find("control_rate_hz"), std::string::npos) << s->message;
  o.sets.clear();
  o.plant = "robot";
  const tn::Stage p = tn::configure(o, tn::Console{"teleop_follower", true}, cfg);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->code, tn::kExitUsage);
  EXPECT_NE(p->message.find("--plant"), std::string::npos) << p->message;
}

// The whole follower session in one process: pre-roll on the leader's stream, t = 0 at the
// leader's origin + preroll, a 0.15 s silence held and resynchronised, every instant of the
// leader's stream assembled into a row, every tick's state written, and no tick allocating.
TEST(TickLoop, FollowerSessionAgainstAFakeLeaderHoldsOnSilenceAndAllocatesNothing) {
  Follower f(2.0);
  ASSERT_GT(f.cfg.nx, 0);
  const VecX& X0 = f.cfg.robot().X();
  VecX target(X0.size());
  for (Eigen::Index i = 0; i < X0.size(); ++i) target[i] = X0[i] + (i == 0 ? 0.01 : 0.0);  // 1 cm beside the start
  FakeLeader leader(f.clock, target, f.cfg.tbar_in, f.cfg.period_ns, tn::preroll_s(f.peer_ann), 2.0);
  leader.silence(0.8, 0.95);  // beyond the gate's hold timeout (50 ms), within the supervisor's peer timeout (0.25 s)
  tn::Recorder rec(f.cfg.sc, f.recorder());
  rec.start();
  tn::TickLoop loop(f.o, f.cfg, leader, rec, f.clock, f.peer_ann);
  const Ran ran = run_to_end(loop, f.cfg.period_ns);
  const std::uint64_t ticks = ran.ticks;
  rec.stop();
  ASSERT_EQ(ran.r, tn::TickLoop::Tick::done);
  const tn::SessionState& s = loop.session();
  EXPECT_TRUE(s.started);
  EXPECT_FALSE(s.diverged) << s.divergence_reason;
  EXPECT_LT(s.late_start_s, 0.05);
  EXPECT_EQ(ran.allocations, 0u) << "over " << ticks << " ticks";

  // Modes: run at t = 0, hold within the hold timeout (50 ms) of the silence, resync once it ends.
  std::vector<tn::ModeEvent> ev(loop.events(), loop.events() + loop.event_count());
  std::string seen;
  for (const auto& e : ev) seen += std::to_string(e.t_s) + " " + to_string(e.to) + " (" + to_string(e.cause) + ")\n";
  ASSERT_GE(ev.size(), 3u) << seen;
  EXPECT_EQ(ev[0].to, tn::GateMode::run);
  EXPECT_EQ(ev[0].cause, tn::GateCause::session_start);
  const auto hold =
      std::find_if(ev.begin(), ev.end(), [](const tn::ModeEvent& e) { return e.to == tn::GateMode::hold; });
  ASSERT_NE(hold, ev.end());
  EXPECT_EQ(hold->cause, tn::GateCause::peer_silent);
  // The last delivered stamp is 0.8 s, seen at 0.8 + Tbar: the gate holds 50 ms of silence later
  // (a host stall of this VM, up to 50 ms, can only make the tick that sees it later).
  const double hold_due = 0.8 + f.cfg.tbar_in + f.o.hold_timeout_s;
  EXPECT_GE(hold->t_s, hold_due - 0.005);
  EXPECT_LE(hold->t_s, hold_due + 0.06);
  const auto resync = std::find_if(hold, ev.end(), [](const tn::ModeEvent& e) { return e.to == tn::GateMode::resync; });
  ASSERT_NE(resync, ev.end());
  EXPECT_GE(resync->t_s, 0.95 + f.cfg.tbar_in - 0.01);
  EXPECT_EQ(resync->cause, tn::GateCause::peer_back);
  const auto back = std::find_if(resync, ev.end(), [](const tn::ModeEvent& e) { return e.to == tn::GateMode::run; });
  ASSERT_NE(back, ev.end()) << seen;
  EXPECT_EQ(back->cause, tn::GateCause::resync_done);
  EXPECT_NEAR(loop.counts().hold_time_s, 0.15 - f.o.hold_timeout_s, 0.06);

  // Rows: every leader instant of the session that was delivered met our state of that instant.
  const tn::RowCounts rows = rec.counts();
  const double in_session = (2.0 - 0.15) / f.cfg.dt;  // the duration less the silence
  EXPECT_NEAR(static_cast<double>(leader.delivered_in_session_), in_session, 5.0);
  EXPECT_EQ(rows.written + rows.unassembled + rows.dropped, leader.delivered_in_session_);
  EXPECT_EQ(rows.unassembled, 0u);
  EXPECT_EQ(rows.dropped, 0u);
  // Our own stream: one state per tick, its seq on the tick grid (a deadline the host made us
  // miss is skipped, as the loop re-phases), the session's with storage terms.
  EXPECT_EQ(leader.seq_backwards_, 0u);
  EXPECT_EQ(leader.seq_skipped_, ran.missed);
  EXPECT_EQ(leader.written_, ticks);
  EXPECT_GT(leader.written_in_session_, static_cast<std::uint64_t>(0.9 * (2.0 + f.cfg.tail_s) / f.cfg.dt));
  EXPECT_GT(leader.reports_, 0u);
  EXPECT_EQ(loop.stream().streams(), 1u);
}

// A direct link with the loops out of phase: every leader sample of instant g arrives 0.6 periods
// before its stamp (as from a peer whose clock leads by that, within the stream's lead margin),
// so always before the follower's own tick g, whatever the phase of the two tick grids. The loop
// holds it until that tick; then the supervisor's assembler and the rows both meet it with the
// follower's state of that instant, and none is lost as "too new".
TEST(TickLoop, APeerSampleThatComesBeforeOurTickWaitsForItAndIsAssembledOnce) {
  Follower f(1.0);
  ASSERT_GT(f.cfg.nx, 0);
  FakeLeader leader(f.clock, f.cfg.robot().X(), -0.6 * f.cfg.dt, f.cfg.period_ns, tn::preroll_s(f.peer_ann), 1.0);
  leader.storage_count_ = static_cast<std::uint8_t>(tn::NodeSupervision::kTerms);
  tn::Recorder rec(f.cfg.sc, f.recorder());
  rec.start();
  tn::TickLoop loop(f.o, f.cfg, leader, rec, f.clock, f.peer_ann);
  const Ran ran = run_to_end(loop, f.cfg.period_ns);
  rec.stop();
  ASSERT_EQ(ran.r, tn::TickLoop::Tick::done);
  EXPECT_EQ(ran.allocations, 0u);
  const tn::LoopCounts& n = loop.counts();
  const tn::RowCounts rows = rec.counts();
  // A stall of the host can deliver several instants in one tick: still held, still in order.
  EXPECT_GE(n.peer_first_kept, leader.delivered_in_session_);
  EXPECT_EQ(n.peer_first_overflow, 0u);
  // The loop may end holding samples of instants after its last tick (more after a late last
  // tick), never one of the session's: those were all released into rows (below).
  EXPECT_LE(loop.peer_first_pending(), n.peer_first_kept - leader.delivered_in_session_);
  EXPECT_EQ(rows.unassembled, 0u);
  EXPECT_EQ(rows.written, leader.delivered_in_session_);
  // The assembler also takes the samples of the tail after the duration (the rows do not).
  const auto mon = loop.supervision().summary("follower");
  const auto& na = mon["checks"]["dissipation"]["not_assembled"];
  EXPECT_GE(mon["assembled"].get<std::uint64_t>(), leader.delivered_in_session_) << mon["checks"].dump();
  EXPECT_EQ(na["too_new"].get<std::uint64_t>(), 0u) << mon["checks"].dump();
  EXPECT_EQ(na["too_old"].get<std::uint64_t>(), 0u) << mon["checks"].dump();
}

namespace {
// A follower whose leader streams with this delay (negative: stamped in the follower's future),
// run until its 0.2 s stream wait ends.
struct NoStream {
  tn::Stage stage;
  std::uint64_t accepted = 0;
};
NoStream run_without_a_usable_stream(double delay_s) {
  Follower f(1.0);
  f.o.peer_timeout_s = 0.2;
  FakeLeader leader(f.clock, f.cfg.robot().X(), delay_s, f.cfg.period_ns, tn::preroll_s(f.peer_ann), 1.0);
  tn::Recorder rec(f.cfg.sc, f.recorder());
  tn::TickLoop loop(f.o, f.cfg, leader, rec, f.clock, f.peer_ann);
  NoStream out;
  out.stage = loop.run();
  out.accepted = loop.counts().accepted;
  return out;
}
}  // namespace

// A stream that never starts ends the run with kExitNoPeer, and the message says whether
// nothing came or what was refused: the summary is not written on that path, so a failing
// deployment's log is all a reader has.
TEST(TickLoop, AStreamThatNeverStartsSaysWhatArrivedAndWhy) {
  const NoStream silent = run_without_a_usable_stream(30.0);  // nothing arrives within the wait
  ASSERT_TRUE(silent.stage.has_value());
  EXPECT_EQ(silent.stage->code, tn::kExitNoPeer);
  EXPECT_NE(silent.stage->message.find("no state arrived"), std::string::npos) << silent.stage->message;
  // Stamped 1 s in the follower's future: a clock offset far beyond the late margin.
  const NoStream ahead = run_without_a_usable_stream(-1.0);
  ASSERT_TRUE(ahead.stage.has_value());
  EXPECT_EQ(ahead.stage->code, tn::kExitNoPeer);
  EXPECT_NE(ahead.stage->message.find(" accepted, refused: from_future "), std::string::npos) << ahead.stage->message;
  EXPECT_NE(ahead.stage->message.find("the newest was -1.0"), std::string::npos) << ahead.stage->message;
  EXPECT_EQ(ahead.accepted, 0u);
}
