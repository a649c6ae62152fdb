// The one supervisor per node: the only thing that switches a node's mode.
//   sync     -> waiting for the peer (matched, compatible, clock offset known); coupling off
//   run      -> RTSBT in force, premises believed to hold
//   degraded -> premises strained (late samples, a monitor violation): lambda reduced,
//               leader damped, coupling still on
//   hold     -> peer lost or link unusable: follower holds (zero flow / hold torque),
//               leader damped only; returns through sync. A follower also holds while its
//               leader holds, and leaves sync only within couple_gap_m of the leader's tip.
//   fault    -> non-finite values: latched until reset()
// Entering run/degraded ramps the coupling in with a C^1 ramp factor 0..1 the controller
// multiplies in; hold/sync ramp it out. Thresholds have hysteresis and dwell times.
// Every transition is logged (time, from, to, cause) in a fixed-capacity ring.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace teleop::monitor {

enum class Mode : std::uint8_t { kSync, kRun, kDegraded, kHold, kFault };
enum class Cause : std::uint8_t {
  kNone,
  kPeerReady,     // peer alive and synced long enough
  kPeerLost,      // deadline / liveliness
  kLateRate,      // late-sample rate above threshold
  kDissipation,   // dissipation check violated
  kBound,         // ultimate bound violated
  kPrecondition,  // delay above Tbar_i or lambda Tbar >= 1
  kViolationPersists,
  kRecovered,  // everything clear long enough
  kNonFinite,
  kReset,
  kChatter,          // the command chatters tick to tick (sampled-data instability)
  kSensorFrozen,     // the measurement stopped following the robot (frozen_check.hpp): fault
  kSampledUnstable,  // explicit law past its sampled-data premise (sampled_gain_check.hpp): fault
  kPeerHolds,        // follower: the leader reports hold or fault (the coupling is bilateral or off)
};

[[nodiscard]] std::string_view to_string(Mode m) noexcept;
[[nodiscard]] std::string_view to_string(Cause c) noexcept;

enum class Role : std::uint8_t { kLeader, kFollower };

struct SupervisorConfig {
  Role role = Role::kFollower;
  double sync_settle_s = 0.5;     // peer ready this long before run
  double ramp_up_s = 2.0;         // coupling ramp-in
  double ramp_down_s = 0.1;       // coupling ramp-out on hold
  double late_degrade = 0.05;     // late fraction entering degraded
  double late_recover = 0.01;     // ... leaving it (hysteresis: < late_degrade)
  double late_hold = 0.5;         // late fraction going to hold
  double recover_clear_s = 2.0;   // all clear this long to return to run (or hold -> sync)
  double degraded_min_s = 1.0;    // minimum stay in degraded
  double violation_hold_s = 3.0;  // a violation lasting this long in degraded -> hold
  double degrade_lambda_factor = 0.7;
  double leader_damping = 20.0;  // N s/m in hold/sync (leader)
  // Follower: couple (sync -> run) only within this distance of the leader's tip as it arrives.
  // A held leader is free in the operator's hand; re-coupled metres away, the soft arm winds up
  // reaching for it and whips (teleop_monitor_eval, Gilbert-Elliott bursts). The leader couples
  // first and its law pulls it to the held follower.
  double couple_gap_m = 0.25;
  double degraded_leader_damping = 5.0;
};

struct SupervisorInputs {
  bool peer_alive = false;   // DDS deadline/liveliness OK
  bool peer_synced = false;  // session announced compatible, clock offset valid
  double late_rate = 0.0;    // windowed fraction of late samples
  bool dissipation_violation = false;
  bool bound_violation = false;
  bool precondition_violation = false;
  bool chatter = false;           // local: the command alternates tick to tick (chatter_check.hpp)
  bool non_finite = false;        // any NaN/Inf in state, command or monitor terms
  bool sensor_frozen = false;     // local: the measured q stopped following a moving reference
  bool sampled_unstable = false;  // local: explicit law with dt lambda_max(M^-1 K) >= 2
  bool peer_holds = false;        // the peer's last report: hold or fault (used by the follower)
  double peer_gap_m = 0.0;        // follower: |X - X_leader| of the leader's newest state
};

struct SupervisorOutputs {
  Mode mode = Mode::kSync;
  double ramp = 0.0;            // multiply the coupling / RTSBT command by this
  double lambda_factor = 1.0;   // pass to LambdaScheduler::step
  bool follower_hold = true;    // follower: blend to the hold command by (1 - ramp)
  double leader_damping = 0.0;  // leader: extra damping, N s/m
  // Fault: the actuators get no command (a pneumatic arm vents, a motor is unpowered). With a
  // measurement that cannot be trusted every law, the hold included, pushes blind; a soft arm
  // under gravity alone is passive and bounded.
  bool actuators_off = false;
  bool changed = false;  // a transition happened this step
};

struct Transition {
  double t = 0.0;
  Mode from = Mode::kSync;
  Mode to = Mode::kSync;
  Cause cause = Cause::kNone;
};

class Supervisor {
 public:
  static constexpr std::size_t kLogCapacity = 64;

  explicit Supervisor(const SupervisorConfig& cfg) : cfg_(cfg) {}

  const SupervisorOutputs& step(double t, double dt, const SupervisorInputs& in) noexcept;
  // Leave fault (operator action); goes to sync.
  void reset(double t) noexcept;

  [[nodiscard]] Mode mode() const noexcept { return out_.mode; }
  [[nodiscard]] const SupervisorOutputs& outputs() const noexcept { return out_; }
  // Transitions, oldest first; i < log_size(). Older ones are overwritten beyond capacity.
  [[nodiscard]] std::size_t log_size() const noexcept { return log_n_ < kLogCapacity ? log_n_ : kLogCapacity; }
  [[nodiscard]] const Transition& log(std::size_t i) const noexcept {
    const std::size_t first = log_n_ < kLogCapacity ? 0 : log_n_ % kLogCapacity;
    return log_[(first + i) % kLogCapacity];
  }
  [[nodiscard]] std::uint64_t transitions() const noexcept { return log_n_; }

 private:
  void go(double t, Mode to, Cause cause) noexcept;
  [[nodiscard]] Cause violation(const SupervisorInputs& in) const noexcept;

  SupervisorConfig cfg_;
  SupervisorOutputs out_;
  double mode_since_ = 0.0;
  double ready_since_ = -1.0;      // sync: peer ready since
  double clear_since_ = -1.0;      // degraded/hold: all clear since
  double violation_since_ = -1.0;  // degraded: violation active since
  double progress_ = 0.0;          // ramp progress 0..1 before smoothing
  std::array<Transition, kLogCapacity> log_{};
  std::uint64_t log_n_ = 0;
};

}  // namespace teleop::monitor
