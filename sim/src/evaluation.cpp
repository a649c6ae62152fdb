#include "teleop/sim/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "teleop/sim/runner.hpp"
#include "teleop/sim/scenario.hpp"
#include "yaml_reader.hpp"

namespace teleop::sim {

using nlohmann::json;

EvalSuite parse_eval_suite(const std::string& text, const std::string& file) {
  detail::Reader r(detail::load_root_mapping(text, file), "", file);
  EvalSuite s;
  s.file = file;
  if (auto d = r.opt_sub("divergence")) {
    s.divergence.tip_speed_m_s = d->num("tip_speed_m_s", s.divergence.tip_speed_m_s);
    s.divergence.coordinate = d->num("coordinate", s.divergence.coordinate);
    s.divergence.sync_error_m = d->num("sync_error_m", s.divergence.sync_error_m);
    d->finish();
  }
  s.perturbation_rad = r.num("perturbation_rad", s.perturbation_rad);
  s.transient_s = r.num("transient_s", s.transient_s);
  s.after_divergence_s = r.num("after_divergence_s", s.after_divergence_s);
  const auto nodes = r.seq("cases");
  if (nodes.empty()) r.fail("cases", "required: a list of cases");
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    detail::Reader c = r.item(nodes[i], "cases", i);
    EvalCase e;
    e.name = c.str("name");
    if (seen[e.name]++) c.fail("name", "'" + e.name + "' appears twice");
    e.scenario = c.str("scenario");
    const std::string kind = c.str("kind");
    if (kind != "nominal" && kind != "fault") c.fail("kind", "expected nominal or fault, got '" + kind + "'");
    e.nominal = kind == "nominal";
    e.fault = c.str("fault", "");
    if (!e.nominal && e.fault.empty()) c.fail("fault", "a fault case says what it injects");
    e.fault_at_s = c.num("fault_at_s", 0.0);
    e.set = c.strings("set");
    e.starts = c.integer("starts", 0);
    if (e.starts < 0) c.fail("starts", "must be >= 0");
    e.duration_s = c.num("duration_s", 0.0);
    c.finish();
    s.cases.push_back(std::move(e));
  }
  r.finish();
  return s;
}

EvalSuite load_eval_suite(const std::string& file) { return parse_eval_suite(detail::read_text_file(file), file); }

namespace {

bool alarm_mode(const std::string& m) { return m == "degraded" || m == "hold" || m == "fault"; }

// Ground truth from one tick of the trajectory (truth plants' tips; the sides' coordinates).
const char* diverging(const TickRecord& r, const DivergenceCriteria& c) {
  auto side = [&c](const SideRecord& s) -> const char* {
    if (!s.present) return nullptr;
    if (!s.X.allFinite() || !s.Xdot.allFinite() || !s.q.allFinite()) return "non-finite state";
    if (s.Xdot.norm() > c.tip_speed_m_s) return "tip speed";
    if (s.q.size() && s.q.cwiseAbs().maxCoeff() > c.coordinate) return "coordinate";
    return nullptr;
  };
  if (const char* w = side(r.follower)) return w;
  if (const char* w = side(r.leader)) return w;
  if (r.sync_error_m > c.sync_error_m) return "sync error";
  return nullptr;
}

void perturb(Scenario& sc, int start, double size) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(7919 * start + 17));
  std::uniform_real_distribution<double> u(-size, size);
  for (double& q : sc.follower.q0) q += u(rng);
  if (sc.leader)
    for (double& q : sc.leader->q0) q += u(rng);
  // Loss and jitter draws differ per start too.
  if (sc.monitoring.link) {
    sc.monitoring.link->leader_to_follower.seed += static_cast<std::uint64_t>(100 * start);
    sc.monitoring.link->follower_to_leader.seed += static_cast<std::uint64_t>(100 * start);
  }
}

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string fmt(double v, const char* f) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

EvalRun run_eval_case(const EvalSuite& suite, const EvalCase& c, int start, bool supervised,
                      const std::string& run_dir) {
  EvalRun out;
  out.case_name = c.name;
  out.fault = c.fault;
  out.nominal = c.nominal;
  out.start = start;
  out.supervised = supervised;
  try {
    const auto dir = std::filesystem::path(suite.file).parent_path();
    std::vector<std::string> set = c.set;
    set.push_back(std::string("monitor.supervise=") + (supervised ? "true" : "false"));
    Scenario sc = load_scenario((dir / c.scenario).string(), set);
    if (sc.mode != Mode::kTeleoperation) throw ScenarioError(sc.file + ": mode: the monitors need teleoperation");
    if (c.duration_s > 0) sc.duration_s = c.duration_s;
    if (start > 0) perturb(sc, start, suite.perturbation_rad);

    RunOptions opt;
    opt.out_dir = run_dir;
    opt.on_tick = [&](const TickRecord& r) {
      if (out.diverged) return;
      if (const char* why = diverging(r, suite.divergence)) {
        out.diverged = true;
        out.divergence_t_s = r.t_s;
        out.divergence_reason = why;
      }
    };
    opt.stop_when = [&](const TickRecord& r) {
      return out.diverged && r.t_s >= out.divergence_t_s + suite.after_divergence_s;
    };
    const RunResult res = run_scenario(sc, opt);
    out.sim_time_s = res.sim_time_s;
    if (res.diverged && !out.diverged) {  // the runner's own bounds (|q|, |X| beyond divergence_limit)
      out.diverged = true;
      out.divergence_t_s = res.sim_time_s;
      out.divergence_reason = "state left the runner's bounds";
    }
    const json& s = res.summary;
    out.sync_rms_m = s["sync_error_m"]["rms"].get<double>();
    const json& mon = s["monitor"];
    // Alarm intervals: a side is alarmed from its transition into degraded/hold/fault until it leaves.
    std::map<std::string, bool> alarmed{{"leader", false}, {"follower", false}};
    std::ostringstream modes;
    int shown = 0;
    for (const auto& ch : mon["mode_changes"]) {
      const double t = ch["t_s"].get<double>();
      const std::string side = ch["side"], to = ch["to"], cause = ch["cause"];
      const bool was = alarmed[side];
      alarmed[side] = alarm_mode(to);
      if (shown++ < 8)
        modes << (shown > 1 ? " " : "") << side[0] << ":" << to << "(" << cause << ")@" << fmt(t, "%.2f");
      if (!alarm_mode(to) || was) continue;
      (t < suite.transient_s ? out.startup_alarms : out.alarms) += 1;
      if (std::isnan(out.first_alarm_t_s) && t >= c.fault_at_s) {
        out.first_alarm_t_s = t;
        out.first_alarm = side + " " + to + " (" + cause + ")";
      }
    }
    // Alarmed already when the fault started (e.g. degraded by a start-up alarm that persisted).
    if (std::isnan(out.first_alarm_t_s)) {
      alarmed = {{"leader", false}, {"follower", false}};
      for (const auto& ch : mon["mode_changes"]) {
        const double t = ch["t_s"].get<double>();
        if (t >= c.fault_at_s) break;
        alarmed[ch["side"]] = alarm_mode(ch["to"]);
      }
      for (const auto& [side, on] : alarmed)
        if (on && c.fault_at_s > 0) {
          out.first_alarm_t_s = c.fault_at_s;
          out.first_alarm = side + " alarmed before the fault";
        }
    }
    if (shown > 8) modes << " ... (" << shown << " changes)";
    out.modes = modes.str();
    out.checked_fraction = 1.0;
    out.law_covered = mon["follower"]["checks"].value("law_covered", true);
    for (const char* side : {"leader", "follower"}) {
      out.chatter_worst_ratio =
          std::max(out.chatter_worst_ratio, mon[side]["checks"]["chatter"]["worst_ratio"].get<double>());
      const json& d = mon[side]["checks"]["dissipation"];
      const double f = d["checked_fraction"].is_number() ? d["checked_fraction"].get<double>() : 0.0;
      if (f <= out.checked_fraction) {
        out.checked_fraction = f;
        out.windows_checked = d["windows_checked"].get<std::uint64_t>();
        out.assembled = d["assembled"].get<std::uint64_t>();
      }
    }
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

json to_json(const EvalRun& r) {
  json j{{"case", r.case_name},
         {"nominal", r.nominal},
         {"start", r.start},
         {"supervised", r.supervised},
         {"sim_time_s", r.sim_time_s},
         {"diverged", r.diverged},
         {"divergence_t_s", num(r.divergence_t_s)},
         {"divergence_reason", r.divergence_reason},
         {"first_alarm_t_s", num(r.first_alarm_t_s)},
         {"first_alarm", r.first_alarm},
         {"startup_alarms", r.startup_alarms},
         {"alarms", r.alarms},
         {"modes", r.modes},
         {"checked_fraction", r.checked_fraction},
         {"windows_checked", r.windows_checked},
         {"assembled", r.assembled},
         {"chatter_worst_ratio", r.chatter_worst_ratio},
         {"law_covered", r.law_covered},
         {"sync_rms_m", r.sync_rms_m}};
  if (r.diverged) {
    j["detected"] = r.detected();
    j["lead_s"] = num(r.detected() ? r.lead_s() : std::numeric_limits<double>::quiet_NaN());
  }
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

EvalTotals eval_totals(const std::vector<EvalRun>& runs) {
  EvalTotals t;
  std::vector<double> leads;
  std::map<std::pair<std::string, int>, const EvalRun*> unsup;
  double rms_u = 0.0, rms_s = 0.0;
  int n_u = 0, n_s = 0;
  for (const auto& r : runs) {
    ++t.runs;
    if (!r.error.empty()) {
      ++t.errors;
      continue;
    }
    if (!r.supervised) unsup[{r.case_name, r.start}] = &r;
    if (r.nominal) {
      (r.supervised ? rms_s : rms_u) += r.sync_rms_m;
      ++(r.supervised ? n_s : n_u);
    }
    if (r.supervised) continue;  // detection and false alarms are judged unsupervised
    if (r.nominal) {
      ++t.nominal_runs;
      t.nominal_hours += r.sim_time_s / 3600.0;
      if (r.law_covered)
        t.min_checked_fraction = std::min(t.min_checked_fraction, r.checked_fraction);
      else
        ++t.nominal_not_covered;
      if (r.diverged) ++t.nominal_diverged;
      t.nominal_alarms += r.alarms;
      if (r.alarms) ++t.nominal_with_alarm;
    } else {
      ++t.fault_runs;
      if (!r.diverged) {
        ++t.fault_bounded;
        if (!std::isnan(r.first_alarm_t_s)) ++t.fault_bounded_alarmed;
      }
    }
    if (r.diverged) {
      ++t.failing;
      if (r.detected()) {
        ++t.detected;
        leads.push_back(r.lead_s());
      }
    }
  }
  for (const auto& r : runs) {
    if (!r.supervised || !r.error.empty()) continue;
    const auto it = unsup.find({r.case_name, r.start});
    if (it == unsup.end() || !it->second->diverged) continue;
    ++t.supervised_failing_pairs;
    if (!r.diverged) ++t.supervised_saved;
  }
  if (!leads.empty()) {
    std::sort(leads.begin(), leads.end());
    const std::size_t n = leads.size();
    t.median_lead_s = n % 2 ? leads[n / 2] : 0.5 * (leads[n / 2 - 1] + leads[n / 2]);
    t.min_lead_s = leads.front();
  }
  t.nominal_sync_rms_unsupervised = n_u ? rms_u / n_u : 0.0;
  t.nominal_sync_rms_supervised = n_s ? rms_s / n_s : 0.0;
  return t;
}

json to_json(const EvalTotals& t) {
  return json{{"runs", t.runs},
              {"errors", t.errors},
              {"nominal_runs", t.nominal_runs},
              {"nominal_diverged", t.nominal_diverged},
              {"nominal_runs_with_alarm", t.nominal_with_alarm},
              {"nominal_alarms", t.nominal_alarms},
              {"nominal_hours", t.nominal_hours},
              {"false_alarms_per_hour", t.nominal_hours > 0 ? t.nominal_alarms / t.nominal_hours : 0.0},
              {"min_checked_fraction", t.min_checked_fraction},
              {"nominal_runs_law_not_covered", t.nominal_not_covered},
              {"fault_runs", t.fault_runs},
              {"fault_runs_bounded", t.fault_bounded},
              {"fault_runs_bounded_alarmed", t.fault_bounded_alarmed},
              {"failing_runs", t.failing},
              {"detected", t.detected},
              {"detection_rate", t.failing ? static_cast<double>(t.detected) / t.failing : 0.0},
              {"median_lead_s", num(t.median_lead_s)},
              {"min_lead_s", num(t.min_lead_s)},
              {"supervised_failing_pairs", t.supervised_failing_pairs},
              {"supervised_saved", t.supervised_saved},
              {"nominal_sync_rms_unsupervised_m", t.nominal_sync_rms_unsupervised},
              {"nominal_sync_rms_supervised_m", t.nominal_sync_rms_supervised}};
}

std::string eval_markdown(const EvalSuite& suite, const std::vector<EvalRun>& runs, const EvalTotals& t,
                          const std::string& label) {
  std::ostringstream o;
  const auto& d = suite.divergence;
  o << "Generated by `teleop_monitor_eval " << std::filesystem::path(suite.file).filename().string() << "` (" << label
    << "). Ground truth: a run diverges at the first tick a tip moves faster than " << fmt(d.tip_speed_m_s, "%g")
    << " m/s, a coordinate exceeds " << fmt(d.coordinate, "%.3g") << ", the tips part by more than "
    << fmt(d.sync_error_m, "%g") << " m, or a state is non-finite. An alarm is a supervisor leaving run (degraded, "
    << "hold, fault); start-up alarms (before " << fmt(suite.transient_s, "%g") << " s) are counted apart.\n\n";
  auto pct = [](int a, int b) { return b ? fmt(100.0 * a / b, "%.0f %%") : std::string("-"); };
  o << "| | |\n|---|---|\n";
  o << "| nominal runs (unsupervised) | " << t.nominal_runs << " (" << fmt(t.nominal_hours, "%.2f") << " h simulated), "
    << t.nominal_diverged << " diverged |\n";
  o << "| false alarms after start-up | " << t.nominal_alarms << " in " << t.nominal_with_alarm
    << " runs: " << fmt(t.nominal_hours > 0 ? t.nominal_alarms / t.nominal_hours : 0.0, "%.1f") << " per hour |\n";
  o << "| smallest checked fraction (windows checked / assembled) | " << fmt(100.0 * t.min_checked_fraction, "%.1f %%")
    << (t.nominal_not_covered ? " (RTSBT runs; " + std::to_string(t.nominal_not_covered) +
                                    " ATSBT runs check no window: the law is not covered)"
                              : std::string())
    << " |\n";
  o << "| failing runs (diverged, unsupervised) | " << t.failing << ", detected before divergence: " << t.detected
    << " (" << pct(t.detected, t.failing) << ") |\n";
  o << "| lead time, median / smallest | "
    << (std::isnan(t.median_lead_s) ? std::string("-") : fmt(t.median_lead_s, "%.2f s")) << " / "
    << (std::isnan(t.min_lead_s) ? std::string("-") : fmt(t.min_lead_s, "%.2f s")) << " |\n";
  o << "| fault runs that stayed bounded | " << t.fault_bounded << " of " << t.fault_runs
    << ", alarmed: " << t.fault_bounded_alarmed << " |\n";
  o << "| failing runs kept bounded by the supervisor | " << t.supervised_saved << " of " << t.supervised_failing_pairs
    << " |\n";
  o << "| nominal sync rms, unsupervised / supervised (mean) | " << fmt(t.nominal_sync_rms_unsupervised, "%.4f m")
    << " / " << fmt(t.nominal_sync_rms_supervised, "%.4f m") << " |\n\n";

  o << "| case | kind | runs | diverged (unsup.) | first alarm (unsup.) | lead | alarms after start-up | checked | "
       "supervised: diverged | sync rms unsup. / sup. |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : suite.cases) {
    int n = 0, div = 0, sdiv = 0, al = 0, ns = 0;
    double first = std::numeric_limits<double>::quiet_NaN(), tdiv = first, lead_min = first, chk = 1.0, rms_u = 0,
           rms_s = 0;
    std::string first_what, err;
    bool covered = true;
    for (const auto& r : runs) {
      if (r.case_name != c.name) continue;
      if (!r.error.empty()) {
        err = r.error;
        continue;
      }
      if (r.supervised) {
        ++ns;
        sdiv += r.diverged;
        rms_s += r.sync_rms_m;
        continue;
      }
      ++n;
      div += r.diverged;
      al += r.alarms;
      rms_u += r.sync_rms_m;
      chk = std::min(chk, r.checked_fraction);
      covered = covered && r.law_covered;
      if (r.diverged && (std::isnan(tdiv) || r.divergence_t_s < tdiv)) tdiv = r.divergence_t_s;
      if (!std::isnan(r.first_alarm_t_s) && (std::isnan(first) || r.first_alarm_t_s < first)) {
        first = r.first_alarm_t_s;
        first_what = r.first_alarm;
      }
      if (r.detected() && (std::isnan(lead_min) || r.lead_s() < lead_min)) lead_min = r.lead_s();
    }
    if (!err.empty()) {
      o << "| " << c.name << " | error: " << err << " |||||||||\n";
      continue;
    }
    o << "| " << c.name << (c.nominal ? "" : " (" + c.fault + ")") << " | " << (c.nominal ? "nominal" : "fault")
      << " | " << n << " | " << div << (div ? " (first " + fmt(tdiv, "%.2f s") + ")" : "") << " | "
      << (std::isnan(first) ? std::string("none") : fmt(first, "%.2f s") + " " + first_what) << " | "
      << (std::isnan(lead_min) ? std::string("-") : ">= " + fmt(lead_min, "%.2f s")) << " | " << al << " | "
      << (covered ? fmt(100.0 * chk, "%.0f %%") : std::string("not covered (ATSBT)")) << " | " << sdiv << " of " << ns
      << " | " << fmt(n ? rms_u / n : 0.0, "%.3f") << " / " << fmt(ns ? rms_s / ns : 0.0, "%.3f") << " |\n";
  }
  return o.str();
}

}  // namespace teleop::sim
