// The "checks" object of summary.json (monitoring.hpp): the same for teleop_sim and the nodes.
#include <cmath>
#include <limits>

#include "teleop/model/basis_model.hpp"

#include "teleop/sim/monitoring.hpp"
#include "teleop/sim/scenario.hpp"

namespace teleop::sim {

monitor::BoundConfig bound_config(const monitor::MonitorSettings& ms, const monitor::RtsbtParams& p) {
  monitor::BoundConfig b = ms.bound;
  b.with_forces = ms.bound_with_forces.value_or(p.mu_h > 0.0 || p.mu_e > 0.0);
  return b;
}

double inertia_uncertainty(const control::LawParams& law, const model::Model& m, bool truth,
                           const std::optional<double>& configured) {
  if (truth) return 0.0;
  if (configured) return *configured;
  if (law.kind != control::LawKind::kRobust || !(law.robust.gamma > 0.0)) return 1.0;
  const auto* basis = dynamic_cast<const model::BasisModel*>(&m);
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < law.theta0.size(); ++j) {
    if (basis && basis->param_kind(static_cast<int>(j)) != model::ParamKind::Inertial) continue;
    smallest = std::min(smallest, law.theta0[j]);
  }
  return smallest > 0.0 && std::isfinite(smallest) ? law.robust.gamma / smallest : 1.0;
}

bool storage_checks_cover(const Scenario& sc) {
  return sc.leader && sc.leader->law.kind == control::LawKind::kRobust &&
         sc.follower.law.kind == control::LawKind::kRobust;
}

model::VecQ sampled_gain_k(const control::LawParams& law) {
  return law.discretization == control::Discretization::kExplicit ? law.K : model::VecQ();
}

nlohmann::json monitor_checks_json(const monitor::MonitorSummary& s, bool bound_with_forces) {
  using nlohmann::json;
  const auto frac = [](std::uint64_t a, std::uint64_t b) {
    return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0;
  };
  return json{
      {"law_covered", s.law_covered},  // false: ATSBT, neither the dissipation nor the bound check applies
      {"dissipation",
       {{"peer_samples", s.peer_samples},
        {"assembled", s.assembled},
        {"windows_checked", s.dissipation_windows},
        {"checked_fraction", frac(s.dissipation_windows, s.assembled)},
        {"windows_violated", s.dissipation_windows_violated},
        {"episodes", s.dissipation_violations},
        {"worst_ratio", s.dissipation_windows ? json(s.dissipation_worst_ratio) : json(nullptr)},
        {"model", s.model_is_truth ? "truth" : "nominal"},
        {"inertia_uncertainty", {{"leader", s.inertia_uncertainty_r}, {"follower", s.inertia_uncertainty_s}}},
        {"measurement_allowance_max_J", s.measurement_allowance_max},
        {"skipped",
         {{"lambda_moving", s.skipped_lambda_moving},
          {"uncoupled", s.skipped_uncoupled},
          {"non_finite", s.skipped_non_finite},
          {"gap", s.skipped_gap},
          {"warming_up", s.skipped_warming_up},
          {"law_not_covered", s.skipped_law_not_covered}}},
        {"not_assembled",
         {{"too_old", s.not_assembled_too_old},
          {"too_new", s.not_assembled_too_new},
          {"empty", s.not_assembled_empty},
          {"non_finite", s.not_assembled_non_finite}}}}},
      {"bound",
       {{"radius_m", std::isfinite(s.bound_radius) ? json(s.bound_radius) : json(nullptr)},
        {"with_forces", bound_with_forces},
        {"episodes", s.bound_violations},
        {"max_ratio", s.bound_max_ratio}}},
      {"preconditions", {{"violations", s.precondition_violations}}},
      {"chatter",
       {{"windows_checked", s.chatter_windows},
        {"windows_flagged", s.chatter_windows_flagged},
        {"episodes", s.chatter_episodes},
        {"worst_ratio", s.chatter_worst_ratio}}},
      {"sampled_gain",
       {{"ticks_checked", s.sampled_gain_ticks},
        {"ticks_unstable", s.sampled_gain_unstable},
        {"max_ratio", s.sampled_gain_max_ratio}}},
      {"frozen_measurement",
       {{"ticks_checked", s.frozen_ticks}, {"episodes", s.frozen_episodes}, {"longest_frozen_s", s.frozen_longest_s}}},
      {"late_samples", s.late_samples}};
}

}  // namespace teleop::sim
