// The node's safety gate: decides, each tick, what remote reference the control law sees.
// run: the delayed peer state as received; hold: a fixed reference at our own position
// (follower) or our own current position (leader: damping only, no coupling); resync:
// a rate-limited ramp from the held reference to the peer's state, so a new peer never
// makes the robot jump. The node's Supervisor (supervision.hpp) drives it: the gate holds
// on the same liveness inputs at the same tick the supervisor goes to hold, and leaves hold
// only when the supervisor allows coupling again (coupling_allowed). No allocation.
#pragma once

#include <cstdint>

#include "teleop/model/types.hpp"

namespace teleop::node {

enum class GateMode : std::uint8_t { sync = 0, run = 1, hold = 3, resync = 5 };
enum class GateCause : std::uint8_t {
  none,
  session_start,
  peer_silent,
  peer_unmatched,
  peer_not_alive,
  peer_back,
  resync_done,
  shutdown,
  supervisor,
  late_join
};
[[nodiscard]] const char* to_string(GateMode m) noexcept;
[[nodiscard]] const char* to_string(GateCause c) noexcept;

struct GateConfig {
  double hold_timeout_s = 0.05;  // silence of the peer's stream that triggers hold (= state deadline QoS)
  // Rate at which the offset between our reference and the peer's state closes while
  // resynchronising: reference = peer + offset, so relative to the peer the reference moves at
  // this speed, and resync ends after |gap| / speed however the peer moves (a ramp chasing the
  // peer's position would never end while the operator moves faster than it).
  double resync_speed_m_s = 0.1;
  // Time to reach that speed, and to brake from it (a trapezoidal speed profile), and over which
  // the peer's own motion is blended in: the reference's velocity is continuous when resync
  // starts and ends (a velocity step times the law's damping is a torque step: 0.05-0.09 Nm per
  // 10 ms at a resync start or end in the fault campaign, with the velocity switched at once).
  // Resync then lasts |gap| / speed + this. A hold brakes the reference velocity it found to 0
  // over the same time (0.146 Nm per 10 ms when a stalled follower's hold switched 0.06 m/s off).
  double resync_ramp_s = 0.2;
  bool hold_tracks_self = false;  // leader: hold reference follows its own tip (no coupling force)
};

struct GateInput {
  double silence_s = 0.0;    // since the last accepted peer sample arrived
  bool peer_matched = true;  // the transport still has a matched writer
  bool peer_alive = true;    // liveliness of the peer's writer (if known)
  bool shutdown = false;
  bool coupling_allowed = true;           // the supervisor is in run/degraded (or its session-start sync)
  const model::VecX* remote_X = nullptr;  // latest accepted peer state
  const model::VecX* remote_Xdot = nullptr;
  const model::VecX* own_X = nullptr;
};

struct GateOutput {
  GateMode mode = GateMode::sync;
  model::VecX X_ref, Xdot_ref;  // what the law uses as the remote state
  bool changed = false;         // mode changed this tick
  GateCause cause = GateCause::none;
};

class SafetyGate {
 public:
  virtual ~SafetyGate() = default;
  // Enter run at the session start (the peer's stream is present). A node that joins a session
  // already running (restarted mid-session: its peer is wherever the operator took it) enters
  // hold at its own position instead, and resyncs at the resync speed like a returning peer.
  virtual void start(const model::VecX& own_X, bool joined_late = false) noexcept = 0;
  [[nodiscard]] virtual const GateOutput& update(const GateInput& in, double dt) noexcept = 0;
  [[nodiscard]] virtual GateMode mode() const noexcept = 0;
};

class HoldGate final : public SafetyGate {
 public:
  explicit HoldGate(const GateConfig& c, int task_dim);
  void start(const model::VecX& own_X, bool joined_late = false) noexcept override;
  [[nodiscard]] const GateOutput& update(const GateInput& in, double dt) noexcept override;
  [[nodiscard]] GateMode mode() const noexcept override { return out_.mode; }

 private:
  void enter(GateMode m, GateCause c) noexcept;
  GateConfig c_;
  GateOutput out_;
  model::VecX held_;
  model::VecX offset_;          // resync: reference minus the peer's state, closing at closing_speed_
  model::VecX remote0_;         // resync: the peer's state when it began (its motion since is blended in)
  double closing_speed_ = 0.0;  // resync: the offset's closing speed now (trapezoidal profile)
  double blend_s_ = 0.0;        // resync: time since it began, up to resync_ramp_s
  // Hold entry: the reference velocity the hold found, braked to 0 on a smoothstep over
  // resync_ramp_s (the hold point moves with it: v0 ramp / 2 at most) instead of switched off.
  void brake(double dt) noexcept;
  model::VecX brake_v0_, brake_v_;  // at hold entry; now
  double brake_s_ = 0.0;
};

}  // namespace teleop::node
