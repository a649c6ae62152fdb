#include "teleop/sim/summary.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::sim {

void SideStats::add(double t_s, const SideRecord& s) {
  if (!s.present || s.tau.size() == 0) return;
  ++ticks_;
  saturated_ += s.saturated ? 1 : 0;
  fallbacks_ += s.implicit_fallback ? 1 : 0;
  const double m = s.tau.cwiseAbs().maxCoeff();
  if (m > max_tau_) {
    max_tau_ = m;
    max_tau_t_ = t_s;
  }
  if (t_s >= kSettleS) max_tau_settled_ = std::max(max_tau_settled_, m);
  const auto cell = static_cast<long>(std::floor(t_s * kGridHz + 1e-9));
  if (cell == last_cell_) return;
  last_cell_ = cell;
  if (tau_grid_.size() == s.tau.size()) tv_ += (s.tau - tau_grid_).cwiseAbs().sum();
  tau_grid_ = s.tau;
  if (s.Xdot.size()) speeds_.add(s.Xdot.norm());
}

nlohmann::json SideStats::finish(double sim_time_s) const {
  using nlohmann::json;
  if (ticks_ == 0) return nullptr;
  const bool any = speeds_.count() > 0;
  const double p99 = any ? speeds_.percentile(0.99) : 0.0;  // to the 1 mm/s bin
  const double vmax = any ? speeds_.max() : 0.0;            // exact
  return {{"max_abs_torque", max_tau_},
          {"max_abs_torque_t_s", max_tau_t_},
          {"max_abs_torque_after_settle", max_tau_settled_},
          {"settle_s", kSettleS},
          {"saturated_ticks", saturated_},
          {"ticks", ticks_},
          {"saturated_fraction", static_cast<double>(saturated_) / static_cast<double>(ticks_)},
          {"implicit_fallback_ticks", fallbacks_},
          {"torque_variation_Nm_per_s", sim_time_s > 0 ? tv_ / sim_time_s : 0.0},
          {"tip_speed_m_s", {{"max", vmax}, {"p99", p99}, {"grid_hz", kGridHz}, {"samples", speeds_.count()}}}};
}

SummaryBuilder::SummaryBuilder(std::string scenario, std::vector<Phase> full, bool has_obstacles, bool has_walls)
    : scenario_(std::move(scenario)), has_obstacles_(has_obstacles), has_walls_(has_walls) {
  for (auto& p : full) phases_.push_back(PhaseStats{p});
}

void SummaryBuilder::add(const TickRecord& r) {
  const double dt = steps_ ? r.t_s - last_t_ : 0.0;
  last_t_ = r.t_s;
  ++steps_;
  const double e = r.sync_error_m;
  sum_sq_ += e * e;
  max_err_ = std::max(max_err_, e);
  final_err_ = e;
  for (const SideRecord* s : {&r.leader, &r.follower}) {
    if (!s->present || s->tau.size() == 0) continue;
    const double m = s->tau.cwiseAbs().maxCoeff();
    if (m > max_tau_) {
      max_tau_ = m;
      max_tau_t_ = r.t_s;
    }
  }
  leader_stats_.add(r.t_s, r.leader);
  follower_stats_.add(r.t_s, r.follower);
  min_clear_ = std::min(min_clear_, r.min_clearance_m);
  max_pen_ = std::max(max_pen_, r.penetration_m);
  const double fh = r.leader.force.size() ? r.leader.force.norm() : 0.0;
  if (r.penetration_m > 0) {
    ++contact_ticks_;
    contact_time_s_ += dt;
    contact_Fh_sum_ += fh;
    contact_Fe_max_ = std::max(contact_Fe_max_, r.follower.force.size() ? r.follower.force.norm() : 0.0);
  }
  robust_in_r_ += r.leader.robust_inside ? 1 : 0;
  robust_in_s_ += r.follower.robust_inside ? 1 : 0;
  dist_in_s_ += r.follower.disturbance_inside ? 1 : 0;

  while (current_ < phases_.size() && r.t_s >= phases_[current_].phase.end_s - 1e-12) ++current_;
  if (current_ >= phases_.size()) return;
  PhaseStats& ps = phases_[current_];
  if (!ps.seen) {
    ps.seen = true;
    ps.start_sync_error_m = e;
    leader_at_phase_start_ = r.leader.X;
  }
  ps.max_sync_error_m = std::max(ps.max_sync_error_m, e);
  ps.final_sync_error_m = e;
  ps.max_abs_Fh_N = std::max(ps.max_abs_Fh_N, fh);
  if (r.leader.present && leader_at_phase_start_.size() == r.leader.X.size())
    ps.leader_drift_m = std::max(ps.leader_drift_m, (r.leader.X - leader_at_phase_start_).norm());
}

nlohmann::json SummaryBuilder::finish(double sim_time_s, double wall_s, bool diverged, const std::string& reason) {
  using nlohmann::json;
  json j;
  j["scenario"] = scenario_;
  j["steps"] = steps_;
  j["sim_time_s"] = sim_time_s;
  j["wall_s"] = wall_s;
  j["realtime_factor"] = wall_s > 0 ? sim_time_s / wall_s : 0.0;
  j["diverged"] = diverged;
  if (diverged) j["divergence_reason"] = reason;
  const double rms = steps_ ? std::sqrt(sum_sq_ / static_cast<double>(steps_)) : 0.0;
  j["sync_error_m"] = {{"rms", rms}, {"max", max_err_}, {"final", final_err_}};
  json ph = json::array();
  for (const auto& p : phases_) {
    json o;
    o["start_s"] = p.phase.start_s;
    o["end_s"] = p.phase.end_s;
    o["kind"] = p.phase.target ? "forced" : "free";
    if (p.phase.target) {
      std::vector<double> t(p.phase.target->data(), p.phase.target->data() + p.phase.target->size());
      o["target"] = t;
    } else {
      o["target"] = nullptr;
    }
    o["final_sync_error_m"] = p.final_sync_error_m;
    o["start_sync_error_m"] = p.start_sync_error_m;
    o["max_sync_error_m"] = p.max_sync_error_m;
    o["leader_drift_m"] = p.leader_drift_m;
    o["max_abs_Fh_N"] = p.max_abs_Fh_N;
    ph.push_back(o);
  }
  j["phases"] = ph;
  j["max_abs_torque"] = max_tau_;
  j["max_abs_torque_t_s"] = max_tau_t_;
  j["leader"] = leader_stats_.finish(sim_time_s);
  j["follower"] = follower_stats_.finish(sim_time_s);
  j["min_obstacle_distance_m"] = has_obstacles_ ? json(min_clear_) : json(nullptr);
  j["max_wall_penetration_m"] = has_walls_ ? json(max_pen_) : json(nullptr);
  if (has_walls_) {
    j["contact"] = {{"time_s", contact_time_s_},
                    {"mean_abs_Fh_N", contact_ticks_ ? contact_Fh_sum_ / static_cast<double>(contact_ticks_) : 0.0},
                    {"max_abs_Fe_N", contact_Fe_max_}};
  }
  const double n = steps_ ? static_cast<double>(steps_) : 1.0;
  j["boundary_layer_fraction"] = {{"robust_leader", static_cast<double>(robust_in_r_) / n},
                                  {"robust_follower", static_cast<double>(robust_in_s_) / n},
                                  {"disturbance_follower", static_cast<double>(dist_in_s_) / n}};
  return j;
}

}  // namespace teleop::sim
