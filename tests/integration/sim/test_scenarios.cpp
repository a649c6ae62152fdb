// Pins the claims of Ch. 4.5 (and the runnability of every scenario file) on the real
// models. Each run is a full scenario in simulated time (a few seconds of wall time).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "teleop/sim/runner.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop;

namespace {
std::string file(const std::string& name) { return std::string(TELEOP_SCENARIO_DIR) + "/" + name + ".yaml"; }

sim::RunResult run(const std::string& name, const std::vector<std::string>& sets = {},
                   std::function<void(const sim::TickRecord&)> hook = {}) {
  const auto sc = sim::load_scenario(file(name), sets);
  sim::RunOptions opt;
  opt.on_tick = std::move(hook);
  return sim::run_scenario(sc, opt);
}

// Leader displacement in the free phase that follows each let-go (Remark 4.3).
std::vector<double> let_go_drifts(const sim::RunResult& r) {
  std::vector<double> d;
  for (std::size_t i = 1; i < r.phases.size(); ++i)
    if (!r.phases[i].phase.target && r.phases[i - 1].phase.target) d.push_back(r.phases[i].leader_drift_m);
  return d;
}
}  // namespace

// 4.5.2: bounded over 80 s, and synchronised at the end of every free-motion phase.
// Threshold: at a free-phase end the robots are nearly at rest (Xdot ~ 0), so while
// J_s s_s is inside the disturbance boundary layer, lambda ||e_s|| = ||J_s s_s - Xdot_s||
// <= varepsilon_s, i.e. ||e_s|| <= varepsilon_s / lambda = 0.01 / 1.4 = 7.1 mm, and with the
// robots at rest the undelayed sync error equals ||e_s||. The proof's own ultimate bound
// sqrt(xi / lambda_min(Q)) = sqrt(0.0125 / 0.02) = 0.79 m is far looser. The run has no torque
// or rate limits and no curvature limits (the bend-vector chart and the implicit law made them
// unnecessary: docs/control.md "Discrete time"); what the patches used to hide is asserted here:
// the follower's torque after the start-up, its tip speed and its torque variation.
TEST(SpatialRtsbt, BoundedOver80sAndSynchronisedAtEveryFreePhaseEnd) {
  const auto sc = sim::load_scenario(file("spatial_rtsbt"));
  const double threshold = sc.follower.law.disturbance.varepsilon / sc.gains.lambda;
  const auto r = run("spatial_rtsbt");
  ASSERT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_NEAR(r.sim_time_s, 80.0, 1e-9);
  int free_phases = 0;
  for (const auto& p : r.phases) {
    EXPECT_LT(p.final_sync_error_m, p.phase.target ? 2.0 * threshold : threshold)
        << "phase ending at " << p.phase.end_s;
    if (!p.phase.target) ++free_phases;
  }
  EXPECT_EQ(free_phases, 6);
  const auto& f = r.summary["follower"];
  EXPECT_LE(f["max_abs_torque_after_settle"].get<double>(), 20.0);
  EXPECT_LE(f["tip_speed_m_s"]["max"].get<double>(), 5.0);
  EXPECT_LE(f["torque_variation_Nm_per_s"].get<double>(), 726.0 / 5.0);  // 5x below the explicit (theta, phi) run
  EXPECT_EQ(f["saturated_ticks"].get<int>(), 0);
  std::printf(
      "sync rms %.4f m, follower |tau| after 0.5 s %.2f Nm, tip speed max %.2f m/s, torque variation %.1f Nm/s\n",
      r.summary["sync_error_m"]["rms"].get<double>(), f["max_abs_torque_after_settle"].get<double>(),
      f["tip_speed_m_s"]["max"].get<double>(), f["torque_variation_Nm_per_s"].get<double>());
}

// A chaotic run is a sampled-data symptom, not a property of the law: starts perturbed by
// 1e-9 rad give nearly the same run (the explicit (theta, phi) run spread 0.41-0.96 m rms over
// starts 1e-15 apart). 30 s covers the start-up and two pushes.
TEST(SpatialRtsbt, StartsPerturbedBy1e9GiveNearlyTheSameRun) {
  const auto sc = sim::load_scenario(file("spatial_rtsbt"));
  std::vector<double> rms;
  for (int k = 0; k < 4; ++k) {
    std::string q0 = "follower.q0=[";
    for (std::size_t i = 0; i < sc.follower.q0.size(); ++i) {
      char b[40];
      std::snprintf(b, sizeof b, "%s%.17g", i ? ", " : "",
                    sc.follower.q0[i] + ((k >> (i % 2)) & 1 ? 1e-9 : -1e-9) * (k > 0));
      q0 += b;
    }
    q0 += "]";
    const auto r = run("spatial_rtsbt", {q0, "duration_s=30"});
    ASSERT_FALSE(r.diverged) << "start " << k << ": " << r.divergence_reason;
    rms.push_back(r.summary["sync_error_m"]["rms"].get<double>());
  }
  const auto [lo, hi] = std::minmax_element(rms.begin(), rms.end());
  std::printf("sync rms over 4 starts: %.6f - %.6f m (spread %.3g)\n", *lo, *hi, *hi / *lo - 1.0);
  EXPECT_LT(*hi / *lo - 1.0, 0.01);
}

// In the bend-vector chart a segment passes through straight like through any other posture.
// Started with segment 1 bent 0.12 rad and moving at -2 rad/s towards straight (the start
// that made the (theta, phi) follower diverge at once without curvature limits), it crosses
// and the run stays smooth.
TEST(SpatialRtsbt, SegmentsPassThroughStraight) {
  double min_bend = 1e9, min_x = 1e9;
  const auto r =
      run("spatial_rtsbt", {"duration_s=12", "follower.q0=[0.12, 0.0, 0.26, 0.0]", "follower.qdot0=[-2.0, 0, 0, 0]"},
          [&](const sim::TickRecord& t) {
            if (!t.follower.present) return;
            min_bend = std::min(min_bend, std::hypot(t.follower.q[0], t.follower.q[1]));
            min_x = std::min(min_x, t.follower.q[0]);
          });
  ASSERT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_LT(min_x, 0.0);  // it crossed to the other side of straight
  EXPECT_LT(min_bend, 0.05);
  EXPECT_LE(r.summary["follower"]["max_abs_torque_after_settle"].get<double>(), 20.0);
  std::printf("segment 1: min |bend| %.4f rad, min theta_x %.3f rad\n", min_bend, min_x);
}

// 4.5.3 / Fig. 4.7: with the sub-task no listed point comes within r of an obstacle;
// without it some do.
TEST(SpatialAvoid, ListedPointsStayOutsideSafeDistance) {
  const auto sc = sim::load_scenario(file("spatial_rtsbt_avoid"));
  const double r_safe = sc.follower.subtasks.collision.r;
  const auto with = run("spatial_rtsbt_avoid");
  ASSERT_FALSE(with.diverged) << with.divergence_reason;
  const double d_with = with.summary["min_obstacle_distance_m"].get<double>();
  EXPECT_GT(d_with, r_safe);
  const auto without = run("spatial_rtsbt_avoid", {"follower.subtasks.collision.enabled=false", "duration_s=55"});
  ASSERT_FALSE(without.diverged);
  const double d_without = without.summary["min_obstacle_distance_m"].get<double>();
  EXPECT_LT(d_without, r_safe);
  std::printf("min clearance: with avoidance %.3f m, without %.3f m (r = %.2f m)\n", d_with, d_without, r_safe);
}

// 4.5.1 / Remark 4.3: at the let-go instants the adaptive law shows the larger transient.
// Measured as the leader's displacement in the free phase after the operator lets go.
// 36 s covers the let-gos at 15 s and 30 s (ATSBT later diverges: see docs/control.md).
// Pins the shipped start only: the ATSBT run is chaotic and fragile. Of six starts perturbed by
// 1e-15 relative in q_s(0), five diverged within 36 s (6-18 s; unprojected adaptation, docs/control.md).
TEST(SpatialAtsbtVsRtsbt, AdaptiveHasLargerLetGoTransient) {
  const auto robust = run("spatial_atsbt_vs_rtsbt", {"law=rtsbt", "duration_s=36"});
  const auto adaptive = run("spatial_atsbt_vs_rtsbt", {"law=atsbt", "duration_s=36"});
  ASSERT_FALSE(robust.diverged) << robust.divergence_reason;
  ASSERT_FALSE(adaptive.diverged) << adaptive.divergence_reason;
  const auto dr = let_go_drifts(robust), da = let_go_drifts(adaptive);
  ASSERT_EQ(dr.size(), 2u);
  ASSERT_EQ(da.size(), 2u);
  for (std::size_t i = 0; i < dr.size(); ++i) {
    std::printf("let-go %zu: leader drift robust %.4f m, adaptive %.4f m (ratio %.1f)\n", i, dr[i], da[i],
                da[i] / dr[i]);
    EXPECT_GT(da[i], 2.0 * dr[i]);
  }
}

// 4.5.4: penetration stays bounded and the operator keeps feeling the contact.
TEST(SpatialWall, PenetrationBoundedAndOperatorFeelsBlockedFollower) {
  auto mean_fh = [](double& sum, int& n, double& mn) {
    return [&](const sim::TickRecord& r) {
      if (r.t_s < 20.0 || r.t_s >= 25.0) return;
      const double f = r.leader.force.norm();
      sum += f;
      ++n;
      mn = std::min(mn, f);
    };
  };
  double s1 = 0, m1 = 1e9, s0 = 0, m0 = 1e9;
  int n1 = 0, n0 = 0;
  const auto wall = run("spatial_rtsbt_wall", {}, mean_fh(s1, n1, m1));
  const auto free = run("spatial_rtsbt_wall", {"environment.walls=[]", "duration_s=25"}, mean_fh(s0, n0, m0));
  ASSERT_FALSE(wall.diverged) << wall.divergence_reason;
  const double pen = wall.summary["max_wall_penetration_m"].get<double>();
  EXPECT_GT(pen, 0.0);
  EXPECT_LT(pen, 0.05);
  EXPECT_GT(wall.summary["contact"]["time_s"].get<double>(), 5.0);
  const double with_wall = s1 / n1, without_wall = s0 / n0;
  std::printf("||F_h|| over 20-25 s: with wall mean %.2f N (min %.2f), without %.2f N; penetration %.4f m\n", with_wall,
              m1, without_wall, pen);
  EXPECT_GT(m1, 1.0);
  EXPECT_GT(with_wall, without_wall + 0.5);
}

// Zero delay, true parameters as the nominal ones, no disturbance, robust terms off: the law
// cancels the real spatial models exactly and the start-up sync error (0.17 m) converges
// (exponentially, rate lambda).
TEST(SpatialRtsbt, ExactNominalCancellationConvergesWithZeroDelay) {
  const auto r = run("spatial_rtsbt", {"duration_s=8", "integrator=rk4", "operator.schedule=[]",
                                       "delay.leader_to_follower_s=0", "delay.follower_to_leader_s=0",
                                       "follower.theta0=[1.0, 1.0, 0.4, 0.25]", "leader.theta0=[1.0, 1.0]",
                                       "follower.disturbance={}", "follower.robust.gamma=0", "leader.robust.gamma=0",
                                       "follower.disturbance_rejection=null", "leader.disturbance_rejection=null"});
  ASSERT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_GT(r.summary["sync_error_m"]["max"].get<double>(), 0.1);
  EXPECT_LT(r.summary["sync_error_m"]["final"].get<double>(), 1e-5);
}

TEST(Scenarios, EveryShippedFileParsesAndStartsCleanly) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(TELEOP_SCENARIO_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    const auto sc = sim::load_scenario(e.path().string(), {"duration_s=0.5"});
    const auto r = sim::run_scenario(sc, sim::RunOptions{});
    EXPECT_FALSE(r.diverged) << e.path() << ": " << r.divergence_reason;
  }
  EXPECT_EQ(n, 8);  // + planar_rtsbt_rig.yaml (the HIL rig, docs/hil.md)
}

TEST(TeleopSimCli, UnknownKeyStopsWithFileAndKey) {
  const auto dir = std::filesystem::temp_directory_path() / "teleop_sim_cli_test";
  std::filesystem::create_directories(dir);
  const auto bad = dir / "bad.yaml";
  std::ifstream in(file("planar_rtsbt_exp"));
  std::ofstream(bad) << in.rdbuf() << "follower_typo: 1\n";
  const std::string cmd = std::string(TELEOP_SIM_EXE) + " --scenario " + bad.string() + " --out " +
                          (dir / "o").string() + " 2>" + (dir / "err.txt").string();
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 1);
  std::ifstream err(dir / "err.txt");
  const std::string msg((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find(bad.string() + ": follower_typo: unknown key"), std::string::npos) << msg;
}

TEST(TeleopSimCli, WritesSummaryLogAndPlots) {
  const auto dir = std::filesystem::temp_directory_path() / "teleop_sim_cli_run";
  std::filesystem::remove_all(dir);
  const std::string cmd = std::string(TELEOP_SIM_EXE) + " --scenario " + file("planar_rtsbt_exp") + " --out " +
                          dir.string() + " --set duration_s=6 -q";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["scenario"], "planar_rtsbt_exp");
  EXPECT_EQ(j["steps"], 6000);
  EXPECT_EQ(j["diverged"], false);
  EXPECT_TRUE(j["min_obstacle_distance_m"].is_null());
  EXPECT_TRUE(j["max_wall_penetration_m"].is_null());
  EXPECT_EQ(j["phases"].size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(dir / "log.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "traces.png"));
}
