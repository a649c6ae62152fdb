// summary.json: the figures a run is judged by (issue 4): sync error rms/max/final, per
// phase the error at its end, max torque, obstacle clearance, wall penetration, plus
// per-phase transients (leader drift after let-go, Remark 4.3) and contact forces.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "teleop/delay/stats.hpp"
#include "teleop/sim/operator.hpp"
#include "teleop/sim/records.hpp"

namespace teleop::sim {

struct PhaseStats {
  Phase phase;
  double start_sync_error_m = 0.0;
  double max_sync_error_m = 0.0;
  double final_sync_error_m = 0.0;
  double leader_drift_m = 0.0;  // max ||X_r(t) - X_r(start)|| inside the phase
  double max_abs_Fh_N = 0.0;    // max ||F_h|| inside the phase
  bool seen = false;
};

// What one side's torque and tip did: the figures that tell a sampled-data defect (a torque at
// its limit, chatter, a whip) from a smooth run. Variation and speeds are taken on a fixed
// 100 Hz grid, whatever the control rate, so a 1 kHz run and its continuous-time reference
// (or a node's log) compare like for like.
class SideStats {
 public:
  static constexpr double kGridHz = 100.0;
  static constexpr double kSettleS = 0.5;  // the start-up transient left out of the torque peak
  void add(double t_s, const SideRecord& s);
  [[nodiscard]] nlohmann::json finish(double sim_time_s) const;

 private:
  std::size_t ticks_ = 0, saturated_ = 0, fallbacks_ = 0;
  double max_tau_ = 0.0, max_tau_t_ = 0.0, max_tau_settled_ = 0.0;
  double tv_ = 0.0;  // sum over joints of |tau(t_k+1) - tau(t_k)| on the grid
  long last_cell_ = -1;
  model::VecQ tau_grid_;
  // Tip speed on the grid, 1 mm/s bins to 100 m/s: constant memory however long the session
  // (a vector of every sample grew 47 KiB/min in a node, measured by deploy/launch/soak.sh).
  delay::Histogram speeds_{1e-3, 100000};
};

class SummaryBuilder {
 public:
  SummaryBuilder(std::string scenario, std::vector<Phase> full_schedule, bool has_obstacles, bool has_walls);
  void add(const TickRecord& r);

  // Fills the timing fields and returns the JSON document.
  [[nodiscard]] nlohmann::json finish(double sim_time_s, double wall_s, bool diverged, const std::string& reason);

  [[nodiscard]] const std::vector<PhaseStats>& phases() const { return phases_; }

 private:
  std::string scenario_;
  std::vector<PhaseStats> phases_;
  bool has_obstacles_, has_walls_;
  std::size_t steps_ = 0;
  double sum_sq_ = 0.0, max_err_ = 0.0, final_err_ = 0.0;
  double max_tau_ = 0.0, max_tau_t_ = 0.0, min_clear_ = 1e300, max_pen_ = 0.0;
  double contact_time_s_ = 0.0, contact_Fh_sum_ = 0.0, contact_Fe_max_ = 0.0, last_t_ = 0.0;
  std::size_t contact_ticks_ = 0, robust_in_r_ = 0, robust_in_s_ = 0, dist_in_s_ = 0;
  model::VecX leader_at_phase_start_;
  std::size_t current_ = 0;
  SideStats leader_stats_, follower_stats_;
};

}  // namespace teleop::sim
