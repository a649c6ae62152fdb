// All monitors of one node behind one object, so wiring it into the simulator or a node
// is three calls per tick: local_step() with the controller's signals (its LocalTerms go
// into the outgoing state message), on_peer_sample() when the peer's state message is
// played out, on_peer_delay() for every received sample. supervisor_inputs() feeds the
// Supervisor; summary() fills summary.json's "monitor" section. No allocation after
// construction.
#pragma once

#include <array>
#include <cstdint>

#include "teleop/model/types.hpp"
#include "teleop/monitor/bound_check.hpp"
#include "teleop/monitor/chatter_check.hpp"
#include "teleop/monitor/dissipation_check.hpp"
#include "teleop/monitor/frozen_check.hpp"
#include "teleop/monitor/precondition_check.hpp"
#include "teleop/monitor/rtsbt_params.hpp"
#include "teleop/monitor/sampled_gain_check.hpp"
#include "teleop/monitor/storage_assembler.hpp"
#include "teleop/monitor/storage_terms.hpp"
#include "teleop/monitor/supervisor.hpp"
#include "teleop/monitor/windowed_rate.hpp"

namespace teleop::monitor {

struct NodeMonitorConfig {
  Side side = Side::kFollower;
  RtsbtParams params;
  double period_s = 1e-3;
  double max_delay_s = 1.0;  // sizes histories: >= any Tbar_i in use
  DissipationConfig dissipation;
  BoundConfig bound;
  ChatterConfig chatter;           // the local sampled-data chatter check of the command
  FrozenConfig frozen;             // the local check of a measurement that stopped following the robot
  model::VecQ sampled_gain_k;      // K of an explicit law: dt M^-1 K < 2 checked per tick (empty: none)
  std::size_t late_window = 1000;  // samples over which the late rate is measured
  bool model_is_truth = true;      // M in s^T M s: truth (simulation) or nominal Theta^0 (hardware)
  // The dissipation inequality is Thm 4.1's, for RTSBT on both sides. ATSBT's storage adds
  // 1/2 Theta~^T Gamma^-1 Theta~, which needs the true Theta: with it, no window is checked
  // (skipped as law_not_covered), and the ultimate bound (Thm 4.1's ball) is not checked either;
  // the preconditions, late samples, chatter and non-finite checks still run.
  bool law_covered = true;
  // Relative inertia uncertainty of each side's M in s^T M s: |1/2 s^T (M^0 - M) s| <= rho 1/2 s^T M^0 s
  // (0 with the truth). The dissipation check allows that much at both ends of every window.
  double inertia_uncertainty_r = 0.0, inertia_uncertainty_s = 0.0;
};

// Why an assembled sample checked no dissipation window (the caller knows the first two).
enum class CheckGate : std::uint8_t {
  kChecked,       // the theorem's closed loop: checked
  kLambdaMoving,  // the lambda scheduler is moving lambda (Thm 4.1 is for a constant lambda)
  kUncoupled,     // a supervisor holds or ramps the coupling in: not the law's closed loop
};

struct MonitorSummary {
  bool model_is_truth = true;
  bool law_covered = true;  // NodeMonitorConfig::law_covered
  double v1_max = 0.0, v1_last = 0.0, v2_last = 0.0;
  std::uint64_t peer_samples = 0;  // peer records offered for assembly
  std::uint64_t assembled = 0;
  // Peer records that could not be assembled, by reason (peer_samples = assembled + these).
  std::uint64_t not_assembled_too_old = 0, not_assembled_too_new = 0, not_assembled_empty = 0,
                not_assembled_non_finite = 0;
  // Assembled samples that checked no window, by reason (assembled = dissipation_windows + these).
  std::uint64_t skipped_lambda_moving = 0, skipped_uncoupled = 0, skipped_non_finite = 0, skipped_gap = 0,
                skipped_warming_up = 0, skipped_law_not_covered = 0;
  std::uint64_t dissipation_violations = 0;  // episodes (contiguous violating windows)
  std::uint64_t dissipation_windows_violated = 0;
  std::uint64_t dissipation_windows = 0;
  double dissipation_worst_ratio = 0.0;     // max (dV - int rhs) / tolerance; > 1 is a violation
  double dissipation_worst_relative = 0.0;  // max (dV - int rhs) / |int rhs| (tightness)
  std::uint64_t bound_violations = 0;       // episodes
  double bound_radius = 0.0, bound_max_ratio = 0.0;
  std::uint64_t precondition_violations = 0;  // definite delay violations + ticks with lambda Tbar >= 1
  std::uint64_t late_samples = 0;
  bool history_truncated = false;  // a window outgrew its buffer (max_delay_s too small)
  double inertia_uncertainty_r = 0.0, inertia_uncertainty_s = 0.0;  // as configured
  double measurement_allowance_max = 0.0;  // J: largest measurement allowance of an assembled sample
  std::uint64_t dissipation_short_history = 0;
  // The local chatter check (chatter_check.hpp): windows checked, flagged, episodes.
  std::uint64_t chatter_windows = 0, chatter_windows_flagged = 0, chatter_episodes = 0;
  double chatter_worst_ratio = 0.0;
  // The local frozen-measurement check (frozen_check.hpp): ticks checked, episodes, longest run.
  std::uint64_t frozen_ticks = 0, frozen_episodes = 0;
  double frozen_longest_s = 0.0;
  // The explicit law's sampled-data premise (sampled_gain_check.hpp): ticks checked, failing, worst.
  std::uint64_t sampled_gain_ticks = 0, sampled_gain_unstable = 0;
  double sampled_gain_max_ratio = 0.0;
};

// Bits of MonitorReport.violation_flags (the IDL leaves their meaning to the monitor).
enum ViolationBit : std::uint32_t {
  kBitDissipation = 1u << 0,   // last dissipation window violated
  kBitBound = 1u << 1,         // ultimate bound violated (after dwell)
  kBitGainPremise = 1u << 2,   // lambda Tbar >= 1
  kBitDelayPremise = 1u << 3,  // last peer sample's delay definitely above Tbar_i
  kBitLate = 1u << 4,          // any late sample in the late window
  kBitNonFinite = 1u << 5,
  kBitChatter = 1u << 6,       // the command chatters tick to tick (sampled-data instability)
  kBitSensorFrozen = 1u << 7,  // the measured q stopped following a moving reference
  kBitSampledGain = 1u << 8,   // explicit law: dt lambda_max(M^-1 K) >= 2 (sampled-unstable)
};

// What MonitorReport carries from the monitor: storage[9] in this order, the flags, the count.
struct MonitorReportValues {
  // v1, v2, z^T Q z, ||z||, bound radius, late rate, lambda, (dV - int rhs) / tol of the last window,
  // the measurement allowance of the last assembled sample (J, storage_terms.hpp)
  std::array<double, 9> storage{};
  std::uint32_t violation_flags = 0;
  std::uint32_t violation_count = 0;  // dissipation + bound episodes + precondition violations
};

class NodeMonitor {
 public:
  explicit NodeMonitor(const NodeMonitorConfig& cfg)
      : cfg_(cfg),
        side_(cfg.side, cfg.params, cfg.period_s, cfg.max_delay_s),
        assembler_(cfg.side, static_cast<std::size_t>((cfg.max_delay_s + 0.5) / cfg.period_s) + 16),
        diss_(cfg.dissipation),
        bound_(cfg.bound, cfg.params),
        pre_(cfg.params),
        chatter_(cfg.chatter),
        frozen_(cfg.frozen),
        sampled_(cfg.sampled_gain_k, cfg.period_s),
        late_(cfg.late_window) {
    assembler_.set_lambda_kp(cfg.params.lambda, cfg.params.k_p);
  }

  // New lambda or bounds (lambda scheduler, playout delay change). While they change,
  // pass valid = false to on_peer_sample: the theorem covers constant parameters only.
  void set_params(const RtsbtParams& p) noexcept {
    cfg_.params = p;
    side_.set_params(p);
    assembler_.set_lambda_kp(p.lambda, p.k_p);
    bound_.set_params(p);
    pre_.set_params(p);
  }

  // This node's tick: returns the terms to send with the state message.
  const LocalTerms& local_step(double t, const model::VecX& x, const SideSignals& sig) noexcept {
    const LocalTerms& terms = side_.step(t, sig);
    assembler_.push_local(t, x, terms);
    gains_ok_ = pre_.gains_ok();
    local_finite_ = terms.finite();
    if (sig.tau) (void)chatter_.push(*sig.tau);
    if (sig.q) (void)frozen_.push(*sig.q, sig.e, cfg_.period_s);
    if (sampled_.enabled()) (void)sampled_.push(sig.mass);
    return terms;
  }

  // The peer's record for instant t_peer_local (its stamp on this node's clock, seconds).
  AssembleResult on_peer_sample(double t_peer_local, const model::VecX& x_peer, const LocalTerms& peer,
                                CheckGate gate = CheckGate::kChecked) noexcept {
    const AssembleResult a = assembler_.assemble(t_peer_local, x_peer, peer);
    ++sum_.peer_samples;
    if (a.status == AssembleStatus::kNonFinite || !peer.finite()) peer_finite_ = false;
    switch (a.status) {
      case AssembleStatus::kOk:
        break;
      case AssembleStatus::kTooOld:
        ++sum_.not_assembled_too_old;
        return a;
      case AssembleStatus::kTooNew:
        ++sum_.not_assembled_too_new;
        return a;
      case AssembleStatus::kEmpty:
        ++sum_.not_assembled_empty;
        return a;
      case AssembleStatus::kNonFinite:
        ++sum_.not_assembled_non_finite;
        return a;
    }
    const bool valid = gate == CheckGate::kChecked && cfg_.law_covered;
    if (gate == CheckGate::kLambdaMoving) ++sum_.skipped_lambda_moving;
    if (gate == CheckGate::kUncoupled) ++sum_.skipped_uncoupled;
    if (gate == CheckGate::kChecked && !cfg_.law_covered) ++sum_.skipped_law_not_covered;
    const AssembledStorage& v = a.value;
    ++sum_.assembled;
    sum_.v1_max = std::max(sum_.v1_max, v.v1);
    sum_.v1_last = v.v1;
    sum_.v2_last = v.v2;
    sum_.measurement_allowance_max = std::max(sum_.measurement_allowance_max, v.measurement);
    last_ = v;
    // V_2: valid with or without external forces (their power terms cancel exactly).
    const double allowance =
        cfg_.inertia_uncertainty_r * v.kinetic_r + cfg_.inertia_uncertainty_s * v.kinetic_s + v.measurement;
    last_diss_ = diss_.push(v.t, v.v2, v.zqz, cfg_.params.xi, v.unmodelled, valid, allowance);
    if (cfg_.law_covered) last_bound_ = bound_.push(v.t, v.z_norm);
    return a;
  }

  // The node's reference source switched (hold, resync): see FrozenMeasurementCheck::reference_switched.
  void reference_switched() noexcept { frozen_.reference_switched(); }

  // Every sample received from the peer: its measured one-way delay and whether it was late.
  void on_peer_delay(double delay_s, double uncertainty_s, bool late) noexcept {
    const Side peer = cfg_.side == Side::kLeader ? Side::kFollower : Side::kLeader;
    last_delay_state_ = pre_.push_delay(peer, delay_s, uncertainty_s);
    late_.push(late);
    if (late) ++sum_.late_samples;
  }

  // The other direction (this node's own state to the peer): the delay the peer measured
  // and reported (e.g. in its MonitorReport). Counts toward the precondition check only.
  void on_reported_own_delay(double delay_s, double uncertainty_s) noexcept {
    (void)pre_.push_delay(cfg_.side, delay_s, uncertainty_s);
  }

  [[nodiscard]] SupervisorInputs supervisor_inputs(bool peer_alive, bool peer_synced,
                                                   bool other_non_finite = false) const noexcept {
    SupervisorInputs in;
    in.peer_alive = peer_alive;
    in.peer_synced = peer_synced;
    in.late_rate = late_.rate();
    in.dissipation_violation = last_diss_.violated;
    in.bound_violation = last_bound_.violated;
    in.precondition_violation = !gains_ok_;
    in.chatter = chatter_.active();
    in.sensor_frozen = frozen_.active();
    in.sampled_unstable = sampled_.unstable();
    in.non_finite = other_non_finite || !local_finite_ || !peer_finite_;
    return in;
  }

  [[nodiscard]] MonitorSummary summary() const noexcept {
    MonitorSummary s = sum_;
    s.model_is_truth = cfg_.model_is_truth;
    s.law_covered = cfg_.law_covered;
    s.inertia_uncertainty_r = cfg_.inertia_uncertainty_r;
    s.inertia_uncertainty_s = cfg_.inertia_uncertainty_s;
    const auto& d = diss_.counters();
    s.dissipation_violations = d.events;
    s.dissipation_windows_violated = d.violations;
    s.dissipation_windows = d.windows;
    s.dissipation_worst_ratio = d.windows ? d.worst_ratio : 0.0;
    s.dissipation_worst_relative = std::isfinite(d.worst_relative) ? d.worst_relative : 0.0;
    s.bound_violations = bound_.events();
    s.bound_radius = bound_.radius();
    s.bound_max_ratio = bound_.max_ratio();
    s.precondition_violations = pre_.counters().delay_violations + pre_.counters().gain_violations;
    s.history_truncated = side_.history_truncated();
    s.dissipation_short_history = d.short_history;
    s.skipped_non_finite = d.non_finite;
    s.skipped_gap = d.gap;
    s.skipped_warming_up = d.warming_up;
    const auto& ch = chatter_.counters();
    s.chatter_windows = ch.windows;
    s.chatter_windows_flagged = ch.flagged;
    s.chatter_episodes = ch.episodes;
    s.chatter_worst_ratio = ch.worst_ratio;
    const auto& fz = frozen_.counters();
    s.frozen_ticks = fz.ticks;
    s.frozen_episodes = fz.episodes;
    s.frozen_longest_s = fz.longest_frozen_s;
    const auto& sg = sampled_.counters();
    s.sampled_gain_ticks = sg.ticks;
    s.sampled_gain_unstable = sg.unstable;
    s.sampled_gain_max_ratio = sg.max_ratio;
    return s;
  }

  [[nodiscard]] MonitorReportValues report() const noexcept {
    MonitorReportValues r;
    const double tol_ratio = last_diss_.checked && last_diss_.tolerance > 0.0
                                 ? (last_diss_.dv - (last_diss_.allowed - last_diss_.tolerance)) / last_diss_.tolerance
                                 : 0.0;
    r.storage = {last_.v1,     last_.v2,           last_.zqz, last_.z_norm,     bound_.radius(),
                 late_.rate(), cfg_.params.lambda, tol_ratio, last_.measurement};
    const SupervisorInputs in = supervisor_inputs(true, true);
    if (last_diss_.violated) r.violation_flags |= kBitDissipation;
    if (last_bound_.violated) r.violation_flags |= kBitBound;
    if (!gains_ok_) r.violation_flags |= kBitGainPremise;
    if (last_delay_state_ == PremiseState::kViolated) r.violation_flags |= kBitDelayPremise;
    if (late_.count() > 0) r.violation_flags |= kBitLate;
    if (in.non_finite) r.violation_flags |= kBitNonFinite;
    if (in.chatter) r.violation_flags |= kBitChatter;
    if (in.sensor_frozen) r.violation_flags |= kBitSensorFrozen;
    if (in.sampled_unstable) r.violation_flags |= kBitSampledGain;
    const MonitorSummary s = summary();
    r.violation_count = static_cast<std::uint32_t>(s.dissipation_violations + s.bound_violations +
                                                   s.precondition_violations + s.chatter_episodes + s.frozen_episodes);
    return r;
  }

  [[nodiscard]] const AssembledStorage& last_assembled() const noexcept { return last_; }
  [[nodiscard]] const DissipationResult& last_dissipation() const noexcept { return last_diss_; }
  [[nodiscard]] const BoundResult& last_bound() const noexcept { return last_bound_; }
  [[nodiscard]] const PreconditionCounters& preconditions() const noexcept { return pre_.counters(); }
  [[nodiscard]] double late_rate() const noexcept { return late_.rate(); }
  [[nodiscard]] const RtsbtParams& params() const noexcept { return cfg_.params; }

 private:
  NodeMonitorConfig cfg_;
  SideStorage side_;
  StorageAssembler assembler_;
  DissipationCheck diss_;
  BoundCheck bound_;
  PreconditionCheck pre_;
  ChatterCheck chatter_;
  FrozenMeasurementCheck frozen_;
  SampledGainCheck sampled_;
  WindowedRate late_;
  DissipationResult last_diss_;
  BoundResult last_bound_;
  MonitorSummary sum_;
  AssembledStorage last_;
  PremiseState last_delay_state_ = PremiseState::kHolds;
  bool gains_ok_ = true, local_finite_ = true, peer_finite_ = true;
};

}  // namespace teleop::monitor
