// The node's monitors and supervisor (core/monitor), as teleop_sim runs them for one side:
// a NodeMonitor on this side's terms every tick (its LocalTerms travel in the outgoing
// TaskSpaceState.storage), the peer's terms assembled into V_1/V_2 when its sample arrives,
// and the one Supervisor (sync -> run -> degraded -> hold -> fault) whose actions are applied:
// hold / re-coupling through the HoldGate's reference (coupling_allowed), leader damping,
// lambda via the scheduler.
// Allocation only in the constructor and summary(); the per-tick methods never allocate.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include <nlohmann/json.hpp>

#include "teleop/control/task_space_law.hpp"
#include "teleop/model/model.hpp"
#include "teleop/monitor/lambda_scheduler.hpp"
#include "teleop/monitor/node_monitor.hpp"
#include "teleop/monitor/passivity_observer.hpp"
#include "teleop/monitor/supervisor.hpp"
#include "teleop/sim/records.hpp"
#include "teleop/sim/scenario.hpp"
#include "teleop/transport/messages.hpp"

namespace teleop::node {

struct SupervisionOptions {
  bool apply = true;             // false: observe only (modes logged, torque and lambda untouched)
  double peer_timeout_s = 0.25;  // no accepted peer sample this long = peer lost (monitor.peer_timeout)
  // One-way delays are stamp differences of two hosts' clocks plus the transport's hop: a delay
  // within Tbar_i + this is not counted late nor a definite precondition violation.
  double delay_uncertainty_s = 0.002;
};

// What the loop knows about the peer at this tick (the supervisor's liveness inputs).
struct PeerStatus {
  bool alive = false;   // an accepted sample within peer_timeout_s, writer matched, session compatible
  bool synced = false;  // session epoch known, announce compatible
  // The peer's newest tip as it arrived (the law's remote X; null before the first): the
  // follower couples only within couple_gap_m of it (supervisor.hpp).
  const model::VecX* X = nullptr;
};

class NodeSupervision {
 public:
  static constexpr std::size_t kTerms = monitor::LocalTerms::kPacked;

  // leader: this node's side. ctrl: the controller model (its Theta^0 copy gives M: "nominal").
  // Throws std::invalid_argument if the scenario has no leader section.
  NodeSupervision(const sim::Scenario& sc, bool leader, const model::Model& ctrl, double dt,
                  const SupervisionOptions& opt);
  ~NodeSupervision();
  NodeSupervision(const NodeSupervision&) = delete;
  NodeSupervision& operator=(const NodeSupervision&) = delete;

  // Lambda in force for this tick's law (the scheduler's when applying, else the nominal one).
  [[nodiscard]] double lambda() const noexcept;
  [[nodiscard]] double lambda_dot() const noexcept;

  // Every accepted peer sample during the session, when it arrives: its measured one-way delay
  // (late-rate window, the lambda scheduler's inbound peak).
  void on_peer_delay(double delay_s) noexcept;
  // Every accepted peer sample during the session, once this node has run after_law for the
  // instant it shows (on the tick grid: the same double as this node's own t of that instant;
  // TickLoop holds a sample that came first until then): its X and storage terms. Returns true
  // when it was assembled into V_1/V_2 (a peer without monitors sends count < kTerms).
  bool on_peer_state(double t_stamp_s, const model::VecX& X,
                     const std::array<double, transport::kStorageTermsMax>& storage, std::uint8_t count) noexcept;
  // The gate switched the law's reference (hold, resync, run): the local checks that watch the
  // error e re-anchor (NodeMonitor::reference_switched).
  void on_reference_switched() noexcept;
  // Every accepted peer sample: its E_in (TaskSpaceState.energy_in), for the passivity observer.
  void on_peer_energy(double e_in_peer) noexcept;
  // This side's E_in for the outgoing TaskSpaceState.energy_in.
  [[nodiscard]] double energy_in() const noexcept;
  // The peer's MonitorReport: its mode (lambda agreement, log column).
  void on_peer_report(const transport::MonitorReport& r) noexcept;

  // After the law: steps the supervisor on what the monitor knew so far, applies the leader's
  // damping to tau (when applying), runs the local monitor on the applied torque. Returns the terms
  // for the outgoing TaskSpaceState.storage. force_in: F_h (leader), -F_e (follower), (4.18);
  // qdot_noise: the robot's RobotPort::qdot_noise_std (the measurement allowance).
  const std::array<double, kTerms>& after_law(double t, const control::LawOutput& law, const model::VecQ& q,
                                              const model::VecQ& qdot, double qdot_noise, const model::VecX& force_in,
                                              const PeerStatus& peer, model::VecQ& tau) noexcept;

  // The reference gate may couple: the supervisor is in run/degraded, or (before its first
  // run) in the session-start sync, where the peer's state is used as teleop_sim does.
  [[nodiscard]] bool coupling_allowed() const noexcept;
  [[nodiscard]] monitor::Mode mode() const noexcept;
  [[nodiscard]] int peer_mode() const noexcept { return peer_mode_; }  // -1 before the first report
  [[nodiscard]] const monitor::SupervisorOutputs& outputs() const noexcept;
  // The log columns (follower's or leader's own assembly, as this node sees it).
  [[nodiscard]] const sim::MonitorRecord& record() const noexcept { return rec_; }
  void fill_report(transport::MonitorReport& r) const noexcept;
  [[nodiscard]] bool applying() const noexcept { return opt_.apply; }

  // summary.json's "monitor" object (the fields teleop_sim writes, for this side).
  [[nodiscard]] nlohmann::json summary(const char* side_name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> p_;
  SupervisionOptions opt_;
  sim::MonitorRecord rec_;
  int peer_mode_ = -1;
};

}  // namespace teleop::node
