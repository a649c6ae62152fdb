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
}  // namespace

MonitorSettings parse_monitor_settings(const YAML::Node& node, const std::string& file, const std::string& field) {
  MonitorSettings m;
  if (!node || node.IsNull()) return m;
  const Ctx c{file, field};
  check_keys(node, c,
             {"model", "dissipation", "bound", "late_window", "inertia_uncertainty", "chatter", "frozen",
              "lambda_scheduler", "passivity", "supervisor"});
  if (const auto iu = node["inertia_uncertainty"]) {
    const Ctx ci = c.sub("inertia_uncertainty");
    if (!(iu.IsScalar() && iu.Scalar() == "auto")) {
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
  }
  if (const auto v = node["model"]) {
    const std::string s = as_string(v, c.sub("model"));
    if (s == "truth")
      m.model_is_truth = true;
    else if (s == "nominal")
      m.model_is_truth = false;
    else
      c.sub("model").error("unknown model '" + s + "' (truth, nominal)");
  }
  if (const auto d = node["dissipation"]) {
    const Ctx cd = c.sub("dissipation");
    check_keys(d, cd,
               {"window_s", "window_ms", "max_gap_s", "max_gap_ms", "period_s", "period_ms", "abs_tol", "rel_tol"});
    time_field(d, cd, "window", m.dissipation.window_s, true);
    time_field(d, cd, "max_gap", m.dissipation.max_gap_s, true);
    time_field(d, cd, "period", m.dissipation.period_s, true);
    num_field(d, cd, "abs_tol", m.dissipation.abs_tol);
    num_field(d, cd, "rel_tol", m.dissipation.rel_tol);
    // The check keeps a ring of 2 window / period samples, allocated at start-up.
    if (m.dissipation.window_s / m.dissipation.period_s > 1e6)
      cd.sub("period_s").error("window / period must be at most 1e6 samples");
  }
  if (const auto b = node["bound"]) {
    const Ctx cb = c.sub("bound");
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
  if (const auto n = node["late_window"]) {
    m.late_window = as_count(n, c.sub("late_window"));
    if (m.late_window == 0) c.sub("late_window").error("must be >= 1");
  }
  if (const auto ch = node["chatter"]) {
    const Ctx cc = c.sub("chatter");
    check_keys(ch, cc, {"enabled", "window", "ratio", "floor", "persist"});
    m.chatter.enabled = opt_bool(ch, cc, "enabled").value_or(true);
    if (const auto w = ch["window"]) m.chatter.window = as_count(w, cc.sub("window"));
    if (m.chatter.window < 4) cc.sub("window").error("must be >= 4 ticks");
    num_field(ch, cc, "ratio", m.chatter.ratio, true);
    num_field(ch, cc, "floor", m.chatter.floor);
    if (const auto n = ch["persist"]) m.chatter.persist = as_count(n, cc.sub("persist"));
    if (m.chatter.persist == 0) cc.sub("persist").error("must be >= 1");
  }
  if (const auto fz = node["frozen"]) {
    const Ctx cf = c.sub("frozen");
    check_keys(fz, cf, {"enabled", "frozen_ms", "frozen_s", "reference_moved_m"});
    m.frozen.enabled = opt_bool(fz, cf, "enabled").value_or(true);
    time_field(fz, cf, "frozen", m.frozen.frozen_s);
    num_field(fz, cf, "reference_moved_m", m.frozen.reference_moved_m, true);
  }
  if (const auto l = node["lambda_scheduler"]) {
    const Ctx cl = c.sub("lambda_scheduler");
    check_keys(l, cl, {"enabled", "margin", "hysteresis", "lambda_min", "rate_down", "rate_up", "accel"});
    m.lambda_scheduler_enabled = opt_bool(l, cl, "enabled").value_or(true);
    num_field(l, cl, "margin", m.lambda_scheduler.margin);
    if (m.lambda_scheduler.margin >= 1.0) cl.sub("margin").error("must be < 1");
    num_field(l, cl, "hysteresis", m.lambda_scheduler.hysteresis);
    if (m.lambda_scheduler.hysteresis < 0.0 || m.lambda_scheduler.margin + m.lambda_scheduler.hysteresis >= 1.0)
      cl.sub("hysteresis").error("must be >= 0 with margin + hysteresis < 1");
    num_field(l, cl, "lambda_min", m.lambda_scheduler.lambda_min, true);
    num_field(l, cl, "rate_down", m.lambda_scheduler.rate_down, true);
    num_field(l, cl, "rate_up", m.lambda_scheduler.rate_up, true);
    num_field(l, cl, "accel", m.lambda_scheduler.accel, true);
  }
  if (const auto p = node["passivity"]) {
    const Ctx cp = c.sub("passivity");
    check_keys(p, cp, {"enabled", "alpha_max", "observer_only"});
    m.passivity_enabled = opt_bool(p, cp, "enabled").value_or(false);
    num_field(p, cp, "alpha_max", m.passivity.alpha_max, true);
    m.passivity.control = !opt_bool(p, cp, "observer_only").value_or(false);
  }
  if (const auto s = node["supervisor"]) {
    const Ctx cs = c.sub("supervisor");
    check_keys(s, cs,
               {"sync_settle_s", "sync_settle_ms", "ramp_up_s", "ramp_up_ms", "ramp_down_s", "ramp_down_ms",
                "late_degrade", "late_recover", "late_hold", "recover_clear_s", "recover_clear_ms", "degraded_min_s",
                "degraded_min_ms", "violation_hold_s", "violation_hold_ms", "degrade_lambda_factor", "leader_damping",
                "degraded_leader_damping"});
    auto& sc = m.supervisor;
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
  }
  return m;
}

}  // namespace teleop::monitor
