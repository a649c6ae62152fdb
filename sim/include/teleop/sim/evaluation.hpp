// The monitors' labelled evaluation (docs/monitor.md, "Evaluation"): a suite of scenario runs
// whose ground truth is read from the trajectory itself (the first tick a tip moves faster, a
// coordinate grows larger or the two tips part further than stated, or a non-finite state),
// each run unsupervised and supervised, scored by when the supervisors first leave run
// (degraded, hold, fault: the alarm a node acts on). Used by teleop_monitor_eval.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace teleop::sim {

// When a run counts as diverged (ground truth, independent of the monitors).
struct DivergenceCriteria {
  double tip_speed_m_s = 10.0;  // either tip faster than this (nominal: leader <= 5.5, follower <= 1.6 m/s)
  double coordinate = 12.566;   // |q_i| of either side beyond this (4 pi: a PCC wound up twice)
  double sync_error_m = 3.0;    // ||X_s - X_r|| beyond this (twice the largest nominal excursion)
};

struct EvalCase {
  std::string name;
  std::string scenario;          // path, relative to the suite file
  bool nominal = true;           // kind: nominal (premises hold) | fault
  std::string fault;             // what is injected (one line, for the table)
  double fault_at_s = 0.0;       // alarms before this do not detect the fault
  std::vector<std::string> set;  // scenario overrides, as teleop_sim --set
  int starts = 0;                // perturbed starts in addition to the file's own
  double duration_s = 0.0;       // 0: the scenario's
};

struct EvalSuite {
  std::string file;
  DivergenceCriteria divergence;
  double perturbation_rad = 0.01;   // perturbed starts: q0 + U(-p, p) on both sides
  double transient_s = 1.0;         // alarms before this are start-up alarms (reported apart)
  double after_divergence_s = 1.0;  // a diverged run goes on this long, then stops
  std::vector<EvalCase> cases;
};

// Parses a suite file (unknown keys and wrong types stop with "<file>: <field>: <why>").
[[nodiscard]] EvalSuite load_eval_suite(const std::string& file);
[[nodiscard]] EvalSuite parse_eval_suite(const std::string& yaml_text, const std::string& file);

struct EvalRun {
  std::string case_name, fault;
  bool nominal = true, supervised = false;
  int start = 0;
  double sim_time_s = 0.0;
  // Ground truth.
  bool diverged = false;
  double divergence_t_s = std::numeric_limits<double>::quiet_NaN();
  std::string divergence_reason;
  // Alarms: supervisor transitions into degraded, hold or fault (either side).
  double first_alarm_t_s = std::numeric_limits<double>::quiet_NaN();  // first at or after fault_at_s
  std::string first_alarm;                                            // "follower degraded (dissipation)"
  int startup_alarms = 0;                                             // before transient_s
  int alarms = 0;                                                     // at or after transient_s
  std::string modes;                                                  // the transitions, compact
  // What the monitors checked (the denominators), the worse side.
  double checked_fraction = 0.0;
  std::uint64_t windows_checked = 0, assembled = 0;
  bool law_covered = true;           // false: ATSBT, no dissipation or bound check applies
  double chatter_worst_ratio = 0.0;  // the local chatter check's largest window statistic, either side
  double sync_rms_m = 0.0;
  std::string error;  // the scenario failed to load or run
  [[nodiscard]] bool detected() const noexcept { return diverged && first_alarm_t_s < divergence_t_s; }
  [[nodiscard]] double lead_s() const noexcept { return divergence_t_s - first_alarm_t_s; }
};

// Runs one case from one start (0 = the file's q0), supervised or not. Never throws: a
// scenario error is reported in EvalRun::error.
// run_dir: also write that run's teleop_sim outputs (log.csv, summary.json, plots) there.
[[nodiscard]] EvalRun run_eval_case(const EvalSuite& suite, const EvalCase& c, int start, bool supervised,
                                    const std::string& run_dir = "");

[[nodiscard]] nlohmann::json to_json(const EvalRun& r);

// Detection rate, false alarms per hour, lead times, supervision's saves and cost.
struct EvalTotals {
  int runs = 0, errors = 0;
  int nominal_runs = 0, nominal_diverged = 0, nominal_with_alarm = 0, nominal_alarms = 0;
  double nominal_hours = 0.0;
  double min_checked_fraction = 1.0;  // over the runs whose law the checks cover
  int nominal_not_covered = 0;        // nominal runs of a law the storage checks do not cover (ATSBT)
  int fault_runs = 0, fault_bounded = 0, fault_bounded_alarmed = 0;
  int failing = 0, detected = 0;  // failing = diverged (unsupervised), any kind
  double median_lead_s = std::numeric_limits<double>::quiet_NaN();
  double min_lead_s = std::numeric_limits<double>::quiet_NaN();
  int supervised_failing_pairs = 0, supervised_saved = 0;  // failing unsupervised -> bounded supervised
  double nominal_sync_rms_unsupervised = 0.0, nominal_sync_rms_supervised = 0.0;  // means
};
[[nodiscard]] EvalTotals eval_totals(const std::vector<EvalRun>& runs);
[[nodiscard]] nlohmann::json to_json(const EvalTotals& t);

// The docs' tables (markdown): totals, then one row per case (starts aggregated).
[[nodiscard]] std::string eval_markdown(const EvalSuite& suite, const std::vector<EvalRun>& runs, const EvalTotals& t,
                                        const std::string& label);

}  // namespace teleop::sim
