// The node's run stage: the 1 kHz loop on absolute deadlines (pre-roll, session, hold/resync,
// shutdown hold). One tick() takes the peer's arrivals from a PeerLink, runs the gate, the
// supervisor and the law on the robot port, records, and publishes. It does no I/O of its own
// beyond the link, allocates nothing, and can be driven by a test through a fake link.
//
// Session time: the leader's state stream starts at seq 1 on its tick grid; its stamps are
// nominal tick times on the session clock. Both sides put t = 0 at
//   E = origin of the leader's stream + preroll,  preroll = 1 s + Tbar_r + Tbar_s,
// which the follower learns from any leader sample (origin = stamp - (seq - 1) period) long
// before E. Both therefore start together (to the clock offset between the hosts), as in
// teleop_sim, and every sample's stamp says which instant of the other side it shows.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "teleop/delay/stats.hpp"
#include "teleop/node/gate.hpp"
#include "teleop/node/playout.hpp"
#include "teleop/node/recorder.hpp"
#include "teleop/node/stages.hpp"
#include "teleop/node/stream.hpp"
#include "teleop/node/supervision.hpp"
#include "teleop/runtime/periodic_loop.hpp"

namespace teleop::node {

// 1 s + Tbar_r + Tbar_s: the leader's stream runs this long before t = 0 (above).
[[nodiscard]] double preroll_s(const transport::SessionAnnounce& a) noexcept;

struct ModeEvent {
  double t_s = 0.0;
  std::int64_t rt_ns = 0;
  GateMode to = GateMode::sync;
  GateCause cause = GateCause::none;
  double silence_s = 0.0;
};

// What the loop counted, for the summary.
struct LoopCounts {
  std::uint64_t accepted = 0;  // peer states accepted by the stream checks
  std::uint64_t incompatible_announces = 0;
  std::uint64_t reports_sent = 0, peer_reports = 0;
  std::uint64_t caught_up = 0;  // overrun ticks run late to keep the plant on the wall clock
  std::uint64_t events_dropped = 0;
  // Peer samples of an instant this loop had not ticked yet (a direct link: the peer's tick g
  // can come before ours), held and offered after our tick g; offered at once instead (more than
  // 64 ticks ahead of the current tick, or 256 already held).
  std::uint64_t peer_first_kept = 0, peer_first_overflow = 0;
  double max_speed_run = 0.0, max_speed_resync = 0.0, hold_time_s = 0.0;
};

// Where the session stands (after run(): how it ended).
struct SessionState {
  std::int64_t epoch_ns = 0;  // E on the session clock
  bool have_epoch = false, started = false, diverged = false, shutdown_seen = false;
  double late_start_s = 0.0, t = 0.0, shutdown_t = 0.0;
  std::string divergence_reason;
};

class TickLoop {
 public:
  enum class Tick : std::uint8_t { next, done, no_peer };

  // The loop's state, all allocated here. `rec` gets every own state and peer sample.
  TickLoop(const NodeOptions& o, NodeConfig& cfg, PeerLink& link, Recorder& rec, SessionClock& clock,
           const transport::SessionAnnounce& peer_ann);

  // Waits for each deadline and ticks until the session ends (duration + tail, shutdown,
  // divergence); a peer whose stream never starts ends it with kExitNoPeer.
  [[nodiscard]] Stage run();
  // One tick at loop deadline `deadline_ns` (CLOCK_MONOTONIC), the n-th since the start.
  [[nodiscard]] Tick tick(std::uint64_t n, std::int64_t deadline_ns);

  [[nodiscard]] const SessionState& session() const noexcept { return s_; }
  [[nodiscard]] const LoopCounts& counts() const noexcept { return n_; }
  [[nodiscard]] const InboundStream& stream() const noexcept { return stream_; }
  [[nodiscard]] const NodeSupervision& supervision() const noexcept { return supervision_; }
  [[nodiscard]] const std::optional<InboundPlayout>& playout() const noexcept { return playout_; }
  [[nodiscard]] const runtime::LoopStats& loop_stats() const noexcept { return loop_.stats(); }
  [[nodiscard]] const delay::Histogram& one_way() const noexcept { return one_way_; }
  [[nodiscard]] const delay::Histogram& publish_lateness() const noexcept { return publish_lateness_; }
  [[nodiscard]] const ModeEvent* events() const noexcept { return events_.data(); }
  [[nodiscard]] std::size_t event_count() const noexcept { return n_events_; }
  [[nodiscard]] GateMode gate_mode() const noexcept { return gate_.mode(); }
  [[nodiscard]] double wall_s() const noexcept { return wall_s_; }
  [[nodiscard]] std::size_t peer_first_pending() const noexcept { return pf_count_; }

 private:
  void drain_arrivals(std::int64_t now_rt);
  [[nodiscard]] std::string arrivals_said() const;                           // for the no-stream failure
  [[nodiscard]] std::int64_t grid_of(std::int64_t stamp_ns) const noexcept;  // on the session grid
  void poll_peer_topics(std::uint64_t n);
  void start_session_if_due(std::int64_t now_rt);
  void run_steps(std::uint64_t n, std::int64_t now_rt);
  void control_step(std::int64_t g, double tk);
  void check_divergence(double tk);
  void publish(std::uint64_t n, std::int64_t now_rt);
  void record_event(GateMode to, GateCause cause, double silence) noexcept;
  void offer_peer_sample(std::int64_t g, const transport::TaskSpaceState& m) noexcept;
  void offer_peer_first(std::int64_t g) noexcept;

  const NodeOptions& o_;
  NodeConfig& cfg_;
  PeerLink& link_;
  Recorder& rec_;
  SessionClock& clock_;
  const transport::SessionAnnounce peer_ann_;
  RobotPort& robot_;
  control::Side& side_;

  runtime::PeriodicLoop loop_;
  InboundStream stream_;
  HoldGate gate_;
  SupervisionOptions sopt_;
  NodeSupervision supervision_;
  std::optional<InboundPlayout> playout_;
  delay::Histogram one_way_{5e-6, 1000000};  // 5 us bins up to 5 s
  // Nominal tick time -> the state's write call: the sender's share of one_way (wake-up + step).
  delay::Histogram publish_lateness_{1e-6, 100000};
  std::vector<ModeEvent> events_ = std::vector<ModeEvent>(256);
  std::size_t n_events_ = 0;

  std::array<double, NodeSupervision::kTerms> own_terms_{};
  model::VecQ tau_cmd_;
  model::VecX force_in_, rX_, rXdot_, rF_, peer_X_;
  bool have_remote_ = false, peer_compatible_ = true;
  std::int64_t last_arrival_ns_ = 0;
  Arrival last_popped_{};  // the newest arrival of this tick (msg.dim 0: none)
  control::StateMsg ref_;
  transport::TaskSpaceState out_{};
  transport::MonitorReport report_{};
  std::uint64_t report_every_ = 1;
  std::int64_t first_deadline_ = 0, g_prev_ = INT64_MIN;
  std::int64_t stream_wait_deadline_ = 0;  // CLOCK_MONOTONIC: the peer's stream must have started by then
  // The one place a sample that came before our tick of its instant waits (oldest first), so the
  // supervisor's assembler and the recorder both meet it with our state of that instant.
  struct PeerFirst {
    std::int64_t g = 0;
    transport::TaskSpaceState msg{};
  };
  // Room for a stall's worth (the loop catches up to 100 ticks at once) plus the lead below.
  static constexpr std::size_t kPeerFirst = 256;
  static constexpr std::int64_t kPeerFirstLead = 64;  // ticks ahead of this tick a sample may be held
  std::array<PeerFirst, kPeerFirst> peer_first_{};
  std::size_t pf_head_ = 0, pf_count_ = 0;
  std::int64_t own_grid_ = INT64_MIN;  // the newest instant this loop ran its law for
  SessionState s_;
  LoopCounts n_;
  double wall_s_ = 0.0;
};

}  // namespace teleop::node
