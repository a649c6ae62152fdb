// YAML loader for the monitor/supervisor section of a scenario or node config (start-up
// only). A malformed section stops start-up with "<file>: <field>: <reason>". The RTSBT
// gains themselves (lambda, k_p, k_J, Tbar_i, xi) come from the controller's config.
#pragma once

#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

#include "teleop/monitor/bound_check.hpp"
#include "teleop/monitor/chatter_check.hpp"
#include "teleop/monitor/dissipation_check.hpp"
#include "teleop/monitor/frozen_check.hpp"
#include "teleop/monitor/lambda_scheduler.hpp"
#include "teleop/monitor/passivity_observer.hpp"
#include "teleop/monitor/supervisor.hpp"

namespace teleop::monitor {

struct MonitorSettings {
  bool model_is_truth = true;  // "model: truth | nominal"
  DissipationConfig dissipation;
  BoundConfig bound;
  // bound.with_forces as written; unset, the bound is Cor. 4.1.2's whenever the scenario bounds
  // the operator's or the environment's force (resolved by the caller, sim and nodes alike).
  std::optional<bool> bound_with_forces;
  // Relative uncertainty of each side's inertia in the storage (NodeMonitorConfig); unset: the
  // caller derives it (0 with the truth, gamma / min Theta^0 of the inertial entries otherwise).
  std::optional<double> inertia_uncertainty_r, inertia_uncertainty_s;
  std::size_t late_window = 1000;
  ChatterConfig chatter;  // the local chatter check of the command (chatter_check.hpp)
  FrozenConfig frozen;    // the local frozen-measurement check (frozen_check.hpp)
  bool lambda_scheduler_enabled = true;
  LambdaSchedulerConfig lambda_scheduler;  // lambda_nominal filled by the caller from the gains
  bool passivity_enabled = false;
  PassivityConfig passivity;
  SupervisorConfig supervisor;  // role filled by the caller
};

// Example (every field optional):
//   monitor:
//     model: truth
//     dissipation: {window_ms: 50, max_gap_ms: 10, abs_tol: 1e-6, rel_tol: 1e-6}
//     bound: {transient_s: 5, dwell_s: 0.5, margin: 1.0, with_forces: auto}   (auto: Cor. 4.1.2 when forces are
//     bounded) late_window: 1000 chatter: {enabled: true, window: 50, ratio: 0.1, floor: 1e-6, persist: 2} frozen:
//     {enabled: true, frozen_ms: 100, reference_moved_m: 0.005} inertia_uncertainty: auto          (or {leader: 2.0,
//     follower: 1.0}) lambda_scheduler: {enabled: true, margin: 0.05, hysteresis: 0.02, lambda_min: 0.05, rate_down: 2,
//     rate_up: 0.2, accel: 10} passivity: {enabled: false, alpha_max: 200} supervisor: {sync_settle_s: 0.5, ramp_up_s:
//     2, ramp_down_s: 0.1, late_degrade: 0.05,
//                  late_recover: 0.01, late_hold: 0.5, recover_clear_s: 2, degraded_min_s: 1,
//                  violation_hold_s: 3, degrade_lambda_factor: 0.7, leader_damping: 20,
//                  degraded_leader_damping: 5}
[[nodiscard]] MonitorSettings parse_monitor_settings(const YAML::Node& node, const std::string& file,
                                                     const std::string& field);

}  // namespace teleop::monitor
