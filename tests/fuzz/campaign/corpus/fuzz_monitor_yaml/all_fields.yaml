# Every field of a monitor: section (core/monitor/include/teleop/monitor/config_yaml.hpp).
monitor:
  model: nominal
  dissipation: {window_ms: 50, max_gap_ms: 10, period_ms: 1, abs_tol: 1e-6, rel_tol: 1e-6}
  bound: {transient_s: 5, dwell_s: 0.5, margin: 1.0, with_forces: auto}
  late_window: 1000
  chatter: {enabled: true, window: 50, ratio: 0.1, floor: 1e-6, persist: 2}
  frozen: {enabled: true, frozen_ms: 100, reference_moved_m: 0.005}
  inertia_uncertainty: {leader: 2.0, follower: 1.0}
  lambda_scheduler: {enabled: true, margin: 0.05, hysteresis: 0.02, lambda_min: 0.05, rate_down: 2, rate_up: 0.2, accel: 10}
  passivity: {enabled: true, alpha_max: 200, observer_only: false}
  supervisor: {sync_settle_s: 0.5, ramp_up_s: 2, ramp_down_ms: 100, late_degrade: 0.05,
               late_recover: 0.01, late_hold: 0.5, recover_clear_s: 2, degraded_min_s: 1,
               violation_hold_s: 3, degrade_lambda_factor: 0.7, leader_damping: 20,
               degraded_leader_damping: 5}
