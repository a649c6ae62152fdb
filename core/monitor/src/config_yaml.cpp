// Monitor/supervisor settings from YAML (start-up only).
#include "teleop/monitor/config_yaml.hpp"

#include "teleop/delay/yaml_fields.hpp"

namespace teleop::monitor {

namespace {
using namespace teleop::delay::yaml;

void time_field(const YAML::Node& n, const Ctx& c, const char* key, double& out, bool strictly_positive = false) {
  if (const auto v = opt_time(n, c, key))
    out = strictly_positive ? positive(*v, c.sub(std::string(key) + "_s")) : nonneg(*v, c.sub(std::string(key) + "_s"));
}
void num_field(const YAML::Node& n, const Ctx& c, const char* key, double& out, bool strictly_positive = false) {
  if (const auto v = opt_double(n, c, key)) out = strictly_positive ? positive(*v, c.sub(key)) : nonneg(*v, c.sub(key));
}

void parse_inertia_uncertainty(const YAML::Node& iu, const Ctx& ci, MonitorSettings& m) {
  if (iu.IsScalar() && iu.Scalar() == "auto") return;
  if (!iu.IsMap()) ci.error("expected auto or {leader: number, follower: number}");
  check_keys(iu, ci, {"leader", "follower"});
  double r = 0.0, s = 0.0;
  if (iu["leader"]) {
    num_field(iu, ci, "leader", r);
    m.inertia_uncertainty_r = r;
  }
  if (iu["follower"]) {
    num_field(iu, ci, "follower", s);
    m.inertia_uncertainty_s = s;
  }
}

void parse_model(const YAML::Node& v, const Ctx& c, MonitorSettings& m) {
  const std::string s = as_string(v, c);
  if (s == "truth")
    m.model_is_truth = true;
  else if (s == "nominal")
    m.model_is_truth = false;
  else
    c.error("unknown model '" + s + "' (truth, nominal)");
}

void parse_dissipation(const YAML::Node& d, const Ctx& cd, DissipationConfig& o) {
  check_keys(d, cd,
             {"window_s", "window_ms", "max_gap_s", "max_gap_ms", "period_s", "period_ms", "abs_tol", "rel_tol"});
  time_field(d, cd, "window", o.window_s, true);
  time_field(d, cd, "max_gap", o.max_gap_s, true);
  time_field(d, cd, "period", o.period_s, true);
  num_field(d, cd, "abs_tol", o.abs_tol);
  num_field(d, cd, "rel_tol", o.rel_tol);
  // The check keeps a ring of 2 window / period samples, allocated at start-up.
  if (o.window_s / o.period_s > 1e6) cd.sub("period_s").error("window / period must be at most 1e6 samples");
}

void parse_bound(const YAML::Node& b, const Ctx& cb, MonitorSettings& m) {
  check_keys(b, cb, {"transient_s", "transient_ms", "dwell_s", "dwell_ms", "margin", "with_forces"});
  time_field(b, cb, "transient", m.bound.transient_s);
  time_field(b, cb, "dwell", m.bound.dwell_s);
  num_field(b, cb, "margin", m.bound.margin, true);
  if (b["with_forces"] && b["with_forces"].IsScalar() && b["with_forces"].Scalar() == "auto") {
    m.bound_with_forces.reset();
  } else {
    m.bound_with_forces = opt_bool(b, cb, "with_forces");
    if (m.bound_with_forces) m.bound.with_forces = *m.bound_with_forces;
  }
}

void parse_chatter(const YAML::Node& ch, const Ctx& cc, ChatterConfig& o) {
  check_keys(ch, cc, {"enabled", "window", "ratio", "floor", "persist"});
  o.enabled = opt_bool(ch, cc, "enabled").value_or(true);
  if (const auto w = ch["window"]) o.window = as_count(w, cc.sub("window"));
  if (o.window < 4) cc.sub("window").error("must be >= 4 ticks");
  num_field(ch, cc, "ratio", o.ratio, true);
  num_field(ch, cc, "floor", o.floor);
  if (const auto n = ch["persist"]) o.persist = as_count(n, cc.sub("persist"));
  if (o.persist == 0) cc.sub("persist").error("must be >= 1");
}

void parse_frozen(const YAML::Node& fz, const Ctx& cf, FrozenConfig& o) {
  check_keys(fz, cf, {"enabled", "frozen_ms", "frozen_s", "reference_moved_m"});
  o.enabled = opt_bool(fz, cf, "enabled").value_or(true);
  time_field(fz, cf, "frozen", o.frozen_s);
  num_field(fz, cf, "reference_moved_m", o.reference_moved_m, true);
}

void parse_lambda_scheduler(const YAML::Node& l, const Ctx& cl, MonitorSettings& m) {
  check_keys(l, cl, {"enabled", "margin", "hysteresis", "lambda_min", "rate_down", "rate_up", "accel"});
  m.lambda_scheduler_enabled = opt_bool(l, cl, "enabled").value_or(true);
  auto& o = m.lambda_scheduler;
  num_field(l, cl, "margin", o.margin);
  if (o.margin >= 1.0) cl.sub("margin").error("must be < 1");
  num_field(l, cl, "hysteresis", o.hysteresis);
  if (o.hysteresis < 0.0 || o.margin + o.hysteresis >= 1.0)
    cl.sub("hysteresis").error("must be >= 0 with margin + hysteresis < 1");
  num_field(l, cl, "lambda_min", o.lambda_min, true);
  num_field(l, cl, "rate_down", o.rate_down, true);
  num_field(l, cl, "rate_up", o.rate_up, true);
  num_field(l, cl, "accel", o.accel, true);
}

void parse_passivity(const YAML::Node& p, const Ctx& cp, MonitorSettings& m) {
  check_keys(p, cp, {"enabled", "alpha_max", "observer_only"});
  m.passivity_enabled = opt_bool(p, cp, "enabled").value_or(false);
  num_field(p, cp, "alpha_max", m.passivity.alpha_max, true);
  m.passivity.control = !opt_bool(p, cp, "observer_only").value_or(false);
}

void parse_supervisor(const YAML::Node& s, const Ctx& cs, SupervisorConfig& sc) {
  check_keys(s, cs,
             {"sync_settle_s", "sync_settle_ms", "ramp_up_s", "ramp_up_ms", "ramp_down_s", "ramp_down_ms",
              "late_degrade", "late_recover", "late_hold", "recover_clear_s", "recover_clear_ms", "degraded_min_s",
              "degraded_min_ms", "violation_hold_s", "violation_hold_ms", "degrade_lambda_factor", "leader_damping",
              "degraded_leader_damping", "couple_gap_m"});
  time_field(s, cs, "sync_settle", sc.sync_settle_s);
  time_field(s, cs, "ramp_up", sc.ramp_up_s);
  time_field(s, cs, "ramp_down", sc.ramp_down_s);
  sc.late_degrade = prob(s, cs, "late_degrade", sc.late_degrade);
  sc.late_recover = prob(s, cs, "late_recover", sc.late_recover);
  sc.late_hold = prob(s, cs, "late_hold", sc.late_hold);
  if (!(sc.late_recover < sc.late_degrade)) cs.sub("late_recover").error("must be < late_degrade (hysteresis)");
  if (!(sc.late_degrade <= sc.late_hold)) cs.sub("late_hold").error("must be >= late_degrade");
  time_field(s, cs, "recover_clear", sc.recover_clear_s);
  time_field(s, cs, "degraded_min", sc.degraded_min_s);
  time_field(s, cs, "violation_hold", sc.violation_hold_s);
  sc.degrade_lambda_factor = prob(s, cs, "degrade_lambda_factor", sc.degrade_lambda_factor);
  num_field(s, cs, "leader_damping", sc.leader_damping);
  num_field(s, cs, "degraded_leader_damping", sc.degraded_leader_damping);
  num_field(s, cs, "couple_gap_m", sc.couple_gap_m, true);
}

}  // namespace

MonitorSettings parse_monitor_settings(const YAML::Node& node, const std::string& file, const std::string& field) {
  MonitorSettings m;
  if (!node || node.IsNull()) return m;
  const Ctx c{file, field};
  check_keys(node, c,
             {"model", "dissipation", "bound", "late_window", "inertia_uncertainty", "chatter", "frozen",
              "lambda_scheduler", "passivity", "supervisor"});
  if (const auto iu = node["inertia_uncertainty"]) parse_inertia_uncertainty(iu, c.sub("inertia_uncertainty"), m);
  if (const auto v = node["model"]) parse_model(v, c.sub("model"), m);
  if (const auto d = node["dissipation"]) parse_dissipation(d, c.sub("dissipation"), m.dissipation);
  if (const auto b = node["bound"]) parse_bound(b, c.sub("bound"), m);
  if (const auto n = node["late_window"]) {
    m.late_window = as_count(n, c.sub("late_window"));
    if (m.late_window == 0) c.sub("late_window").error("must be >= 1");
  }
  if (const auto ch = node["chatter"]) parse_chatter(ch, c.sub("chatter"), m.chatter);
  if (const auto fz = node["frozen"]) parse_frozen(fz, c.sub("frozen"), m.frozen);
  if (const auto l = node["lambda_scheduler"]) parse_lambda_scheduler(l, c.sub("lambda_scheduler"), m);
  if (const auto p = node["passivity"]) parse_passivity(p, c.sub("passivity"), m);
  if (const auto s = node["supervisor"]) parse_supervisor(s, c.sub("supervisor"), m.supervisor);
  return m;
}

}  // namespace teleop::monitor
