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
};

struct TickRecord {
  double t_s = 0.0;
  SideRecord leader, follower;
  model::VecX reference;     // X_r(t) in teleoperation, X_d(t) in tracking (undelayed)
  double sync_error_m = 0.0;  // ||X_s(t) - X_r(t)|| (or ||X_s - X_d||), undelayed
  double min_clearance_m = std::numeric_limits<double>::infinity();  // listed points vs obstacles
  double penetration_m = 0.0;  // max wall penetration now
};

}  // namespace teleop::sim
