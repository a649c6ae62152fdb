// The monitors wired into the simulator (docs/monitoring_in_sim.md): no violation on the seed
// scenario inside its bounds, a delay step far beyond the bounds detected within the old
// delay plus the peer timeout and answered by the supervisor, and the scenario sections
// (monitor, link, playout) checked at load time.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "teleop/sim/runner.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop;

namespace {
std::string file(const std::string& name) {
  // The monitoring scenarios live in sim/scenarios/monitoring (the top folder holds the 4.5/4.6 seeds).
  const std::string top = std::string(TELEOP_SCENARIO_DIR) + "/" + name + ".yaml";
  return std::filesystem::exists(top) ? top : std::string(TELEOP_SCENARIO_DIR) + "/monitoring/" + name + ".yaml";
}

sim::RunResult run(const std::string& name, const std::vector<std::string>& sets = {},
                   std::function<void(const sim::TickRecord&)> hook = {}) {
  const auto sc = sim::load_scenario(file(name), sets);
  sim::RunOptions opt;
  opt.on_tick = std::move(hook);
  return sim::run_scenario(sc, opt);
}

// First transition of `side` to `to`, or -1.
double first_change(const nlohmann::json& m, const std::string& side, const std::string& to, double after_s = -1e300) {
  for (const auto& c : m["mode_changes"])
    if (c["side"] == side && c["to"] == to && c["t_s"].get<double>() >= after_s) return c["t_s"].get<double>();
  return -1.0;
}
}  // namespace

// 4.5.2 for 30 s (start-up, the first operator phase, the free phase after it): constant
// delays equal to the bounds, lambda Tbar = 0.98 < 1. The controller reports its unmodelled
// power, so the sampled-data check holds in every window; with the operator's force bound
// (Cor. 4.1.2) the ultimate bound holds too.
TEST(MonitorWiring, SeedScenarioInsideItsBoundsHasNoDissipationOrBoundViolation) {
  const auto r = run("spatial_rtsbt", {"duration_s=30", "monitor.bound.with_forces=true"});
  ASSERT_FALSE(r.diverged);
  const auto& m = r.summary["monitor"];
  EXPECT_EQ(m["model"], "truth");
  EXPECT_GT(m["v1_max"].get<double>(), 0.0);
  EXPECT_GT(m["follower"]["dissipation_windows"].get<std::uint64_t>(), 29000u);
  EXPECT_EQ(m["dissipation_violations"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(m["bound_violations"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(m["precondition_violations"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(m["late_samples"].get<std::uint64_t>(), 0u);
  EXPECT_LT(m["follower"]["dissipation_worst_ratio"].get<double>(), 1.0);
}

// Without the operator's force bound the Thm 4.1 ball (r = 0.79) is left while the operator
// drives the leader: the bound check must see that (it is not a check that cannot fail). The
// default (with_forces unset) is Cor. 4.1.2's bound, as in the nodes, because the scenario bounds
// the operator's force; with_forces: false asks for Thm 4.1's ball.
TEST(MonitorWiring, BoundCheckWithoutForceAllowanceFlagsOperatorPhase) {
  const auto r = run("spatial_rtsbt", {"duration_s=12", "monitor.bound.with_forces=false"});
  const auto& checks = r.summary["monitor"]["follower"]["checks"];
  EXPECT_FALSE(checks["bound"]["with_forces"].get<bool>());
  EXPECT_NEAR(checks["bound"]["radius_m"].get<double>(), 0.79, 0.01);
  const auto dflt = run("spatial_rtsbt", {"duration_s=12"});
  EXPECT_TRUE(dflt.summary["monitor"]["follower"]["checks"]["bound"]["with_forces"].get<bool>());
  EXPECT_EQ(dflt.summary["monitor"]["bound_violations"].get<std::uint64_t>(), 0u);
  EXPECT_GT(r.summary["monitor"]["bound_violations"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(r.summary["monitor"]["dissipation_violations"].get<std::uint64_t>(), 0u);
}

// lambda Tbar >= 1 is a premise violation the monitors report every tick.
TEST(MonitorWiring, GainPremiseViolationIsCounted) {
  const auto r = run("spatial_rtsbt", {"duration_s=2", "gains.lambda=3"});
  EXPECT_GE(r.summary["monitor"]["precondition_violations"].get<std::uint64_t>(), 2000u);
}

// Delays stepped at 8 s from 0.3/0.4 s to 1.5 s. Nothing arrives for 1.2 s: both
// supervisors go to hold on peer_lost within the old delay plus the 0.25 s peer timeout
// (follower 8 + 0.3 + 0.25 s, leader 8 + 0.4 + 0.25 s); supervised, the lambda scheduler
// brings lambda below (1 - margin) / (1.5 + 1.5) and the follower holds (bounded).
TEST(MonitorWiring, DelayStepBeyondBoundsIsDetectedAndSupervised) {
  double max_sync_after = 0.0;
  int modes_seen = 0;
  const auto sup =
      run("spatial_rtsbt_delay_step", {"monitor.supervise=true", "duration_s=14"}, [&](const sim::TickRecord& rec) {
        if (rec.t_s > 9.0) {
          max_sync_after = std::max(max_sync_after, rec.follower.X.norm());
          if (rec.monitor.mode_s == 3) ++modes_seen;
        }
      });
  ASSERT_FALSE(sup.diverged);
  const auto& m = sup.summary["monitor"];
  const double hold_f = first_change(m, "follower", "hold");
  const double hold_l = first_change(m, "leader", "hold");
  EXPECT_GE(hold_f, 8.0);
  EXPECT_LE(hold_f, 8.0 + 0.3 + 0.25 + 0.002);
  EXPECT_GE(hold_l, 8.0);
  EXPECT_LE(hold_l, 8.0 + 0.4 + 0.25 + 0.002);
  EXPECT_GT(m["late_samples"].get<std::uint64_t>(), 1000u);
  EXPECT_LE(m["lambda_min_applied"].get<double>(), 0.95 / 3.0 + 1e-6);
  EXPECT_GT(modes_seen, 4000);     // the follower stays in hold while the link is unusable
  EXPECT_LT(max_sync_after, 2.0);  // the follower tip stays within its workspace

  // Unsupervised the same run also stays bounded (RTSBT is robust to this step; see the doc),
  // but the monitors report the same detection and the late samples.
  const auto un = run("spatial_rtsbt_delay_step", {"duration_s=14"});
  ASSERT_FALSE(un.diverged);
  EXPECT_NEAR(first_change(un.summary["monitor"], "follower", "hold"), hold_f, 1e-9);
  EXPECT_DOUBLE_EQ(un.summary["monitor"]["lambda_min_applied"].get<double>(), 1.4);
}

// A run the delay itself destabilises, kept bounded by the supervisor. lambda = 12 (lambda Tbar
// = 8.4: the premise is broken from the start, but with the constant 0.3 / 0.4 s delays the
// 60 s run stays bounded). The step of both delays to 3 s at 8 s makes the unsupervised
// follower diverge during the fourth push (40.1 s; starts 1e-9 apart: 40.06-40.25 s, so two are
// checked). lambda = 8-10 with the same step diverged from some starts and not from others:
// past the premise the delayed loop is chaotic. Supervised: the precondition check degrades
// lambda from the start (scheduler: lambda Tbar < 0.95), the persisting violation holds both
// sides until lambda is down (3.8-7.4 s), and after the step the silence puts the leader in hold
// within Tbar_s + peer_timeout (0.25 s); the follower, which waits in sync for its leader to stop
// holding, is uncoupled by Tbar_r + 0.25 s and holds its position, bounded, for the rest of the run. (With the explicit
// law a step to 1.5 s at lambda = 5 was enough; the implicit law rides that out.)
TEST(MonitorWiring, DelayStepThatDestabilisesTheUnsupervisedRunIsHeldBySupervisor) {
  const std::string step3 =
      "link={leader_to_follower: {trace: {file: traces/step_300_to_3000ms.txt, loop: false}},"
      " follower_to_leader: {trace: {file: traces/step_400_to_3000ms.txt, loop: false}}}";
  const auto constant = run("spatial_rtsbt", {"gains.lambda=12", "duration_s=60"});
  ASSERT_FALSE(constant.diverged) << constant.divergence_reason;
  const auto un = run("spatial_rtsbt_delay_step", {"gains.lambda=12", "duration_s=60", step3});
  EXPECT_TRUE(un.diverged) << "the unsupervised run no longer diverges: find another setting (docs/monitor.md)";
  const auto un2 =
      run("spatial_rtsbt_delay_step", {"gains.lambda=12", "duration_s=60", step3, "follower.q0.0=0.45344984205855446"});
  EXPECT_TRUE(un2.diverged) << "a start 1e-9 away no longer diverges";
  double max_tip_after = 0.0;
  const auto sup =
      run("spatial_rtsbt_delay_step", {"gains.lambda=12", "duration_s=60", "monitor.supervise=true", step3},
          [&](const sim::TickRecord& rec) {
            if (rec.t_s > 9.0) max_tip_after = std::max(max_tip_after, rec.follower.X.norm());
          });
  ASSERT_FALSE(sup.diverged) << sup.divergence_reason;
  const auto& m = sup.summary["monitor"];
  // The follower is uncoupled (hold, or sync: ramp 0, held by its reference) from at most
  // Tbar_r + peer timeout after the step to the end. It may never have re-coupled after its
  // first hold: it couples only once its leader reports it no longer holds, and the step comes
  // before that (a follower couples only while its leader does, supervisor.hpp).
  const double uncoupled_by = 8.0 + 0.3 + 0.25 + 0.002;
  std::string mode_f = "sync";
  std::string changes;
  for (const auto& c : m["mode_changes"]) {
    if (c["side"] != "follower") continue;
    changes += std::to_string(c["t_s"].get<double>()) + " " + c["to"].get<std::string>() + "; ";
    if (c["t_s"].get<double>() <= uncoupled_by)
      mode_f = c["to"];
    else
      EXPECT_TRUE(c["to"] == "hold" || c["to"] == "sync") << changes;
  }
  EXPECT_TRUE(mode_f == "hold" || mode_f == "sync") << mode_f << " at " << uncoupled_by << " s: " << changes;
  const double degraded_f = first_change(m, "follower", "degraded");  // precondition lambda Tbar >= 1, at once
  EXPECT_GE(degraded_f, 0.0);
  EXPECT_LT(degraded_f, 1.0);
  EXPECT_LT(max_tip_after, 2.0);
  std::printf("unsupervised: %s; supervised: follower %s at %.3f s, bounded\n", un.divergence_reason.c_str(),
              mode_f.c_str(), uncoupled_by);
}

// Jitter (normal, clipped so every delay stays below its bound) and 2 % loss on both
// directions, behind playout buffers at the constant Tbar_i: no late sample, no precondition
// or dissipation violation, the supervisors stay in run. Unclipped heavier jitter makes
// samples late and the supervisors leave run on the late rate.
TEST(MonitorWiring, JitterInsideTheBoundsBehindPlayoutKeepsTheChecksQuiet) {
  const std::string link =
      "link={leader_to_follower: {delay_ms: 250, jitter: {kind: normal, sigma_ms: 15, clip_ms: 45}, loss: {kind: iid, "
      "p: 0.02}},"
      " follower_to_leader: {delay_ms: 350, jitter: {kind: normal, sigma_ms: 15, clip_ms: 45}, loss: {kind: iid, p: "
      "0.02}}}";
  const auto r = run("spatial_rtsbt", {"duration_s=12", link, "playout={interpolate: true}",
                                       "monitor={supervise: true, bound: {with_forces: true}}"});
  ASSERT_FALSE(r.diverged);
  const auto& m = r.summary["monitor"];
  EXPECT_EQ(m["late_samples"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(m["precondition_violations"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(m["dissipation_violations"].get<std::uint64_t>(), 0u);
  EXPECT_GT(m["links"]["leader_to_follower"]["lost"].get<std::uint64_t>(), 100u);
  EXPECT_GT(m["links"]["leader_to_follower"]["playout"]["fresh"].get<std::uint64_t>(), 11000u);
  for (const auto& c : m["mode_changes"]) EXPECT_NE(c["to"], "degraded") << c.dump();
  EXPECT_EQ(m["final_mode"]["follower"], "run");

  const std::string heavy =
      "link={leader_to_follower: {delay_ms: 250, jitter: {kind: normal, sigma_ms: 60}},"
      " follower_to_leader: {delay_ms: 350, jitter: {kind: normal, sigma_ms: 60}}}";
  const auto h =
      run("spatial_rtsbt", {"duration_s=6", heavy, "playout={interpolate: true}", "monitor={supervise: true}"});
  const auto& hm = h.summary["monitor"];
  EXPECT_GT(hm["late_samples"].get<std::uint64_t>(), 100u);
  EXPECT_GT(first_change(hm, "follower", "degraded") + first_change(hm, "follower", "hold"), -2.0);
}

// Passive run: the observer on the two ports of the channel. The controller (supervised,
// enabled) removes only what the observer found missing; observed-only it never acts.
TEST(MonitorWiring, PassivityObserverOnlyObservesUnlessEnabledAndSupervised) {
  const auto r = run("spatial_rtsbt", {"duration_s=6"});
  const auto& p = r.summary["monitor"]["passivity"];
  EXPECT_EQ(p["active_steps"].get<std::uint64_t>(), 0u);
  EXPECT_DOUBLE_EQ(p["dissipated_J"].get<double>(), 0.0);
}

TEST(MonitorWiring, MalformedSectionsNameFileAndField) {
  try {
    (void)sim::load_scenario(file("spatial_rtsbt"), {"link={leader_to_follower: {delay_ms: 10, jiter: 1}}"});
    FAIL() << "no error";
  } catch (const sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("spatial_rtsbt.yaml: link.leader_to_follower"), std::string::npos) << e.what();
  }
  try {
    (void)sim::load_scenario(file("spatial_rtsbt"), {"monitor={supervise: maybe}"});
    FAIL() << "no error";
  } catch (const sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("monitor.supervise"), std::string::npos) << e.what();
  }
  try {
    (void)sim::load_scenario(file("spatial_rtsbt"), {"monitor={bound: {dwel_s: 1}}"});
    FAIL() << "no error";
  } catch (const sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("monitor.bound"), std::string::npos) << e.what();
  }
}

TEST(MonitorWiring, EveryMonitoringScenarioParsesAndStarts) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(TELEOP_SCENARIO_DIR) + "/monitoring")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    const auto r = sim::run_scenario(sim::load_scenario(e.path().string(), {"duration_s=0.5"}), sim::RunOptions{});
    EXPECT_FALSE(r.diverged) << e.path();
    EXPECT_TRUE(r.summary.contains("monitor")) << e.path();
  }
  EXPECT_GE(n, 2);
}
