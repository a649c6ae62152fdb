// The runner end to end on the small test arms (fast): registration, files, metrics.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "planar_arm.hpp"
#include "teleop/sim/model_factory.hpp"
#include "teleop/sim/runner.hpp"

using namespace teleop;

namespace {
struct Register {
  Register() {
    sim::register_model("test_arm2", [](const auto&) {
      return std::make_unique<teleop::testing::PlanarArm>(std::vector<double>{1.0, 0.8}, std::vector<double>{1.0, 1.0},
                                                          0.0, 0.0);
    });
    sim::register_model("test_arm3", [](const auto&) {
      return std::make_unique<teleop::testing::PlanarArm>(std::vector<double>{0.7, 0.6, 0.5},
                                                          std::vector<double>{1.0, 0.8, 0.6}, 0.4, 0.25);
    });
  }
} const kRegister;

const char* kPair = R"(
name: planar_pair
duration_s: 12
control_rate_hz: 1000
plant_rate_hz: 2000
gains: {lambda: 1.0, k_r: 1.0, k_J: 0.5}
delay: {leader_to_follower_s: 0.05, follower_to_leader_s: 0.05}
leader:
  model: {preset: test_arm2}
  q0: [0.4, 1.2]
  K: 2
  theta0: [1, 1, 0, 0]
  robust: {gamma: 0.0, epsilon: 0.01}
follower:
  model: {preset: test_arm3}
  q0: [0.6, 0.3, 0.2]
  K: 2
  theta0: [1.0, 0.8, 0.6, 0.4, 0.25]
  robust: {gamma: 0.5, epsilon: 0.01}
  subtasks:
    posture: {gain: 0.5, q_rest: [0.3, 0.3, 0.3]}
operator:
  stiffness: 50
  damping: 20
  force_max: 10
  schedule:
    - {start_s: 2, end_s: 6, target: [0.8, 1.0]}
environment:
  walls:
    - {normal: [1, 0], offset: 1.6}
  obstacles: [[0.0, 1.6]]
  clearance_points: [{body: 2, s: 1.0, label: tip}]
)";
}  // namespace

TEST(Runner, PlanarPairSynchronisesAndWritesEveryOutput) {
  const auto dir = std::filesystem::temp_directory_path() / "teleop_sim_runner_test";
  std::filesystem::remove_all(dir);
  const auto sc = sim::parse_scenario(kPair, "pair.yaml");
  sim::RunOptions opt;
  opt.out_dir = dir.string();
  const auto r = sim::run_scenario(sc, opt);
  EXPECT_FALSE(r.diverged) << r.divergence_reason;
  EXPECT_EQ(r.steps, 12000u);
  ASSERT_EQ(r.phases.size(), 3u);
  EXPECT_LT(r.phases[2].final_sync_error_m, 0.01);
  EXPECT_GT(r.phases[1].max_sync_error_m, 0.05);  // the operator did move the leader

  std::ifstream in(dir / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"scenario", "steps", "sim_time_s", "wall_s", "realtime_factor", "diverged", "sync_error_m",
                        "phases", "max_abs_torque", "min_obstacle_distance_m", "max_wall_penetration_m"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["phases"][1]["kind"], "forced");
  EXPECT_EQ(j["phases"][0]["target"], nullptr);
  EXPECT_TRUE(j["min_obstacle_distance_m"].is_number());
  EXPECT_TRUE(std::filesystem::exists(dir / "log.csv"));
  for (const char* png : {"traces.png", "errors.png", "torques.png", "forces.png"})
    EXPECT_GT(std::filesystem::file_size(dir / png), 1000u) << png;
}

// Zero delay, true parameters, gamma = 0: the law cancels the nominal dynamics exactly and
// the undelayed sync error goes to zero.
TEST(Runner, ExactNominalCancellationWithZeroDelayConverges) {
  auto sc =
      sim::parse_scenario(kPair, "pair.yaml",
                          {"delay.leader_to_follower_s=0", "delay.follower_to_leader_s=0", "follower.robust.gamma=0",
                           "follower.theta0=[1.0, 0.8, 0.6, 0.4, 0.25]", "operator.schedule=[]"});
  sim::RunOptions opt;
  const auto r = sim::run_scenario(sc, opt);
  EXPECT_LT(r.summary["sync_error_m"]["final"].get<double>(), 1e-4);
}

// Tracking without a leader (Ch. 3.4 structure): the tip follows a moving reference.
TEST(Runner, TrackingModeFollowsReference) {
  const char* text = R"(
name: track
mode: tracking
duration_s: 10
gains: {lambda: 5.0, k_r: 0.0, k_J: 0.0}
follower:
  model: {preset: test_arm3}
  q0: [0.6, 0.3, 0.2]
  K: 2
  theta0: [1.2, 1.0, 0.5, 0.3, 0.1]
  robust: {gamma: 0.6, epsilon: 0.01}
  subtasks:
    posture: {gain: 0.5, q_rest: [0.5, 0.5, 0.5]}
reference:
  segments:
    - {start_s: 0, offset: [0.8, 1.0], sin_amp: [0.2, 0.0], cos_amp: [0.0, 0.2], omega: [1.0, 1.0]}
)";
  const auto sc = sim::parse_scenario(text, "track.yaml");
  const auto r = sim::run_scenario(sc, sim::RunOptions{});
  EXPECT_FALSE(r.diverged);
  EXPECT_LT(r.summary["sync_error_m"]["final"].get<double>(), 0.01);
}

TEST(Runner, UnknownPresetNamesTheKey) {
  try {
    (void)sim::run_scenario(sim::parse_scenario(kPair, "pair.yaml", {"leader.model.preset=nope"}), sim::RunOptions{});
    FAIL();
  } catch (const sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("pair.yaml: leader.model.preset"), std::string::npos) << e.what();
  }
}

// The loader cannot know the task dimension: the runner refuses a wall normal or an obstacle of
// another dimension (a 3-D normal dotted with a 2-D tip read past the tip's end), naming the entry.
TEST(Runner, EnvironmentOfAnotherDimensionNamesTheEntry) {
  for (const auto& [ov, field] :
       std::vector<std::pair<std::string, std::string>>{{"environment.walls=[{normal: [1, 0, 0], offset: 1.6}]",
                                                         "pair.yaml: environment.walls.0.normal: need 2 coordinates"},
                                                        {"environment.obstacles=[[0.0, 1.6], [1, 2, 3]]",
                                                         "pair.yaml: environment.obstacles.1: need 2 coordinates"}}) {
    try {
      (void)sim::run_scenario(sim::parse_scenario(kPair, "pair.yaml", {ov}), sim::RunOptions{});
      ADD_FAILURE() << ov;
    } catch (const sim::ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}
