// One control tick of a teleoperation run as plain values: what log.csv rows, the
// summary and the plots are made from. The distributed nodes fill the same record for
// their own side, so the writers below serve both.
#pragma once

#include <limits>

#include "teleop/model/types.hpp"

namespace teleop::sim {

struct SideRecord {
  bool present = false;
  model::VecQ q, qdot, tau;  // tau: commanded (after limits)
  model::VecX X, Xdot, e;    // own tip; e_i = X_remote(t - T) - X_i
  model::VecX force;         // leader: F_h (operator); follower: F_e (on the environment)
  bool robust_inside = false;
  bool disturbance_inside = false;
  bool saturated = false;          // a torque limit clipped the command this tick
  bool implicit_fallback = false;  // the implicit law's prediction model was invalid: explicit law held
};

// One row's worth of monitor values for log.csv.
struct MonitorRecord {
  bool present = false;
  double v1 = 0.0, v2 = 0.0;          // latest assembled V_1, V_2 (follower's view), J
  double v2_bound = 0.0;              // V_2(t0) + int (xi - z^T Q z + unmodelled): what (4.17) allows
  double v1_bound = 0.0;              // the same for V_1: v2_bound + int F_in^T r (= v2_bound + v1 - v2)
  double z_norm = 0.0, radius = 0.0;  // ||z|| and the ultimate-bound radius
  double lambda = 0.0;                // lambda in force
  int mode_r = 0, mode_s = 0;         // monitor::Mode as integers (0 sync, 1 run, 2 degraded, 3 hold, 4 fault)
  double passivity_w_s = 0.0;         // follower port's observed energy W (passivity observer)
};

struct TickRecord {
  double t_s = 0.0;
  SideRecord leader, follower;
  model::VecX reference;      // X_r(t) in teleoperation, X_d(t) in tracking (undelayed)
  double sync_error_m = 0.0;  // ||X_s(t) - X_r(t)|| (or ||X_s - X_d||), undelayed
  double min_clearance_m = std::numeric_limits<double>::infinity();  // listed points vs obstacles
  double penetration_m = 0.0;                                        // max wall penetration now
  MonitorRecord monitor;                                             // storage functions and modes (teleoperation only)
};

}  // namespace teleop::sim
