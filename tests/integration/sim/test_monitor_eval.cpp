// The monitors' labelled evaluation (teleop_monitor_eval, docs/monitor.md "Evaluation") on a
// small suite: a nominal run raises no alarm and checks > 90 % of its samples; a sampled-unstable
// explicit law is caught by the chatter check seconds before it whips; a lambda far past the
// premise is caught at once and the supervisor keeps that run bounded; a frozen sensor is
// flagged; suite files are checked like scenario files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "teleop/sim/evaluation.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop::sim;

namespace {
const std::string kSuiteFile = std::string(TELEOP_SCENARIO_DIR) + "/evaluation/test_suite.yaml";  // for paths only

EvalSuite suite() {
  return parse_eval_suite(R"(
divergence: {tip_speed_m_s: 10.0, coordinate: 12.566, sync_error_m: 3.0}
cases:
  - {name: nominal, scenario: ../spatial_rtsbt.yaml, kind: nominal, duration_s: 20}
  - {name: explicit_k21, scenario: ../spatial_rtsbt.yaml, kind: fault, fault: explicit K 21, duration_s: 8,
     set: ["discretization=explicit", "follower.K=21"]}
  - name: lambda12
    scenario: ../monitoring/spatial_rtsbt_delay_step.yaml
    kind: fault
    fault: lambda 12, delays to 3 s
    duration_s: 45
    set: ["gains.lambda=12",
          "link={leader_to_follower: {trace: {file: traces/step_300_to_3000ms.txt, loop: false}}, follower_to_leader: {trace: {file: traces/step_400_to_3000ms.txt, loop: false}}}"]
  - {name: frozen, scenario: ../spatial_rtsbt.yaml, kind: fault, fault: frozen sensor, fault_at_s: 22, duration_s: 26,
     set: ["follower.sensor_fault={freeze_at_s: 22, freeze_for_s: 2}"]}
  - {name: explicit_k25, scenario: ../spatial_rtsbt.yaml, kind: fault, fault: explicit K 25, duration_s: 3,
     set: ["discretization=explicit", "follower.K=25"]}
  - name: bursts
    scenario: ../spatial_rtsbt.yaml
    kind: fault
    fault: Gilbert-Elliott bursts
    duration_s: 60
    starts: 4
    set: ["link={leader_to_follower: {delay_ms: 300, loss: {kind: gilbert_elliott, p_good_bad: 0.0005, p_bad_good: 0.002, loss_good: 0.0, loss_bad: 1.0}}, follower_to_leader: {delay_ms: 400, loss: {kind: gilbert_elliott, p_good_bad: 0.0005, p_bad_good: 0.002, loss_good: 0.0, loss_bad: 1.0}}}"]
)",
                          kSuiteFile);
}
}  // namespace

TEST(MonitorEval, NominalRunRaisesNoAlarmAndChecksNearlyEverySample) {
  const EvalSuite s = suite();
  const EvalRun r = run_eval_case(s, s.cases[0], 0, false);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_EQ(r.alarms, 0) << r.modes;
  EXPECT_TRUE(std::isnan(r.first_alarm_t_s)) << r.first_alarm;
  EXPECT_GT(r.checked_fraction, 0.9);
  EXPECT_GT(r.assembled, 15000u);
  EXPECT_TRUE(r.law_covered);
  // A perturbed start is a different run with the same verdict.
  const EvalRun p = run_eval_case(s, s.cases[0], 3, false);
  EXPECT_FALSE(p.diverged);
  EXPECT_EQ(p.alarms, 0) << p.modes;
  EXPECT_NE(p.sync_rms_m, r.sync_rms_m);
}

TEST(MonitorEval, SampledUnstableExplicitLawIsCaughtByTheChatterCheckSecondsAhead) {
  const EvalSuite s = suite();
  const EvalRun r = run_eval_case(s, s.cases[1], 0, false);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_TRUE(r.diverged);
  ASSERT_TRUE(r.detected()) << r.modes;
  EXPECT_GT(r.lead_s(), 1.0);
  EXPECT_NE(r.first_alarm.find("chatter"), std::string::npos) << r.first_alarm;
  EXPECT_GT(r.chatter_worst_ratio, 0.1);
  // The run stops shortly after its divergence instead of running out its duration.
  EXPECT_LT(r.sim_time_s, r.divergence_t_s + s.after_divergence_s + 0.01);
}

TEST(MonitorEval, LambdaPastThePremiseIsCaughtAtOnceAndTheSupervisorKeepsTheRunBounded) {
  const EvalSuite s = suite();
  const EvalRun u = run_eval_case(s, s.cases[2], 0, false);
  ASSERT_TRUE(u.error.empty()) << u.error;
  ASSERT_TRUE(u.diverged);
  ASSERT_TRUE(u.detected());
  EXPECT_GT(u.lead_s(), 10.0);
  EXPECT_NE(u.first_alarm.find("precondition"), std::string::npos) << u.first_alarm;
  const EvalRun v = run_eval_case(s, s.cases[2], 0, true);
  EXPECT_FALSE(v.diverged) << v.divergence_reason << " at " << v.divergence_t_s << ": " << v.modes;
  const EvalTotals t = eval_totals({u, v});
  EXPECT_EQ(t.failing, 1);
  EXPECT_EQ(t.detected, 1);
  EXPECT_EQ(t.supervised_failing_pairs, 1);
  EXPECT_EQ(t.supervised_saved, 1);
}

TEST(MonitorEval, FrozenSensorIsFlaggedAfterTheFault) {
  const EvalSuite s = suite();
  const EvalRun r = run_eval_case(s, s.cases[3], 0, false);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_FALSE(std::isnan(r.first_alarm_t_s)) << r.modes;
  // At 22 s the operator moves the leader: 0.1 s of bitwise-equal q and 5 mm of reference motion.
  // (A freeze while the reference rests is not this check's to see: e stays constant; at 12 s the
  // dissipation check flags it 0.3 s later instead, docs/monitor.md.)
  EXPECT_GE(r.first_alarm_t_s, 22.0);
  EXPECT_LT(r.first_alarm_t_s, 22.3);
  EXPECT_NE(r.first_alarm.find("fault (sensor_frozen)"), std::string::npos) << r.first_alarm;
  const EvalRun v = run_eval_case(s, s.cases[3], 0, true);
  EXPECT_FALSE(v.diverged) << v.divergence_reason << ": " << v.modes;
  EXPECT_NE(v.modes.find("fault(sensor_frozen)"), std::string::npos) << v.modes;
}

// The explicit law past dt lambda_max(M^-1 K) = 2 whips in 0.05 s, before any peer sample: the
// local premise check flags it on the first tick and the fault's actuators-off keeps it bounded.
TEST(MonitorEval, ExplicitLawPastItsSampledPremiseIsRefusedOnTheFirstTick) {
  const EvalSuite s = suite();
  const EvalRun u = run_eval_case(s, s.cases[4], 0, false);
  ASSERT_TRUE(u.error.empty()) << u.error;
  ASSERT_TRUE(u.diverged);
  ASSERT_TRUE(u.detected()) << u.modes;
  EXPECT_LT(u.first_alarm_t_s, 0.01);
  EXPECT_NE(u.first_alarm.find("sampled_unstable"), std::string::npos) << u.first_alarm;
  const EvalRun v = run_eval_case(s, s.cases[4], 0, true);
  EXPECT_FALSE(v.diverged) << v.divergence_reason << " at " << v.divergence_t_s << ": " << v.modes;
}

TEST(MonitorEval, SuiteAndSensorFaultErrorsNameFileAndField) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_eval_suite(text, "suite.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("cases: [{name: a, scenario: x.yaml, kind: maybe}]"),
            "suite.yaml: cases.0.kind: expected nominal or fault, got 'maybe'");
  EXPECT_EQ(message("cases: [{name: a, scenario: x.yaml, kind: fault}]"),
            "suite.yaml: cases.0.fault: a fault case says what it injects");
  EXPECT_EQ(message("cases: [{name: a, scenario: x.yaml, kind: nominal, speed: 3}]"),
            "suite.yaml: cases.0.speed: unknown key");
  EXPECT_EQ(message("divergence: {tip_speed: 3}\ncases: [{name: a, scenario: x.yaml, kind: nominal}]"),
            "suite.yaml: divergence.tip_speed: unknown key");
  EXPECT_EQ(message("perturbation_rad: 0.01"), "suite.yaml: cases: required: a list of cases");
  try {
    (void)load_scenario(std::string(TELEOP_SCENARIO_DIR) + "/spatial_rtsbt.yaml",
                        {"follower.sensor_fault={freeze_at_s: 1, freeze_for_s: 0}"});
    FAIL() << "accepted freeze_for_s 0";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("follower.sensor_fault.freeze_for_s: must be > 0"), std::string::npos)
        << e.what();
  }
  // A failing case is an error of its run, not a crash of the batch.
  EvalSuite s = suite();
  s.cases[0].scenario = "../no_such_file.yaml";
  const EvalRun r = run_eval_case(s, s.cases[0], 0, false);
  EXPECT_NE(r.error.find("no_such_file.yaml: cannot open"), std::string::npos) << r.error;
}

// Under Gilbert-Elliott bursts the supervised follower used to re-couple to a leader metres away
// (free in the operator's hand while it held) and whip: starts 1 and 4 of the suite's case, at
// 57.9 s and 52.6 s. A follower now couples only while its leader does and near its tip. The run
// also writes its teleop_sim outputs when asked (--runs-out).
TEST(MonitorEval, UnderLossBurstsTheSupervisedFollowerNeverReCouplesFarFromItsLeader) {
  const EvalSuite s = suite();
  const auto dir = std::filesystem::temp_directory_path() / "teleop_monitor_eval_bursts";
  std::filesystem::remove_all(dir);
  for (int start : {1, 4}) {
    const EvalRun v = run_eval_case(s, s.cases[5], start, true, start == 4 ? dir.string() : std::string());
    ASSERT_TRUE(v.error.empty()) << v.error;
    EXPECT_FALSE(v.diverged) << "start " << start << ": " << v.divergence_reason << " at " << v.divergence_t_s << ": "
                             << v.modes;
    EXPECT_GT(v.alarms, 0) << v.modes;  // the bursts are seen
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "log.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "summary.json"));
  std::filesystem::remove_all(dir);
}
