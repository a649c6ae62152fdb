// teleop_leader --input spacemouse as a process: teleop_spacenavd_emulator plays
// data/push_x.spnav (dead-man held while the cap is pushed along +x, released, the daemon
// drops the connection, pressed again) against a leader and a follower on one DDS domain.
// Checks behaviour only: exit codes, the summary's input block and the leader's motion.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../node/proc.hpp"

using teleop::test::Proc;
using teleop::test::slurp;

namespace {

const std::string kRoot = TELEOP_SOURCE_DIR;
const std::string kScenario = kRoot + "/sim/scenarios/spatial_rtsbt.yaml";

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(TELEOP_TEST_TMP) + "/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Column `name` of a log.csv.
std::vector<double> column(const std::string& csv, const std::string& name) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  int idx = -1, i = 0;
  std::istringstream hs(line);
  for (std::string h; std::getline(hs, h, ','); ++i)
    if (h == name) idx = i;
  std::vector<double> out;
  if (idx < 0) return out;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell;
    for (int k = 0; k <= idx && std::getline(ls, cell, ','); ++k) {
    }
    out.push_back(std::stod(cell));
  }
  return out;
}

}  // namespace

// --input browser drags a target (tests/integration/dashboard/test_dashboard_input.cpp drives it).
TEST(LeaderInput, BrowserWithAForceCommandIsAConfigErrorNamingTheField) {
  const std::string dir = fresh_dir("browser");
  Proc l({TELEOP_LEADER_EXE, "--config", kScenario, "--input", "browser", "--domain", "93", "--set",
          "operator.input.command=force"},
         dir + "/l.log");
  EXPECT_EQ(l.wait_for(std::chrono::seconds(30)), 2);
  EXPECT_NE(slurp(dir + "/l.log").find("operator.input.command: --input browser drags a target"), std::string::npos)
      << slurp(dir + "/l.log");
}

TEST(LeaderInput, BadDeviceMapIsAConfigErrorNamingTheField) {
  const std::string dir = fresh_dir("badmap");
  Proc l({TELEOP_LEADER_EXE, "--config", kScenario, "--input", "spacemouse", "--domain", "93", "--set",
          "operator.input.spacemouse.axes=[x, q, y]"},
         dir + "/l.log");
  EXPECT_EQ(l.wait_for(std::chrono::seconds(30)), 2);
  EXPECT_NE(slurp(dir + "/l.log").find("operator.input.spacemouse.axes: unknown axis 'q'"), std::string::npos)
      << slurp(dir + "/l.log");
}

TEST(LeaderInput, EmulatedSpacemouseMovesTheLeaderHoldsAndReconnects) {
  const std::string dir = fresh_dir("session");
  const std::string sock = dir + "/spnav.sock";
  Proc emu(
      {TELEOP_SPNAVD_EMULATOR_EXE, "--socket", sock, "--script", kRoot + "/tests/integration/input/data/push_x.spnav"},
      dir + "/emu.log");
  Proc f({TELEOP_FOLLOWER_EXE, "--config", kScenario, "--dds", "cyclonedds", "--domain", "93", "--duration", "14",
          "--log", dir + "/follower", "--no-plots", "-q"},
         dir + "/f.log");
  Proc l({TELEOP_LEADER_EXE, "--config", kScenario, "--dds", "cyclonedds", "--domain", "93", "--duration", "14",
          "--log", dir + "/leader", "--no-plots", "--input", "spacemouse", "--input-device", sock},
         dir + "/l.log");
  ASSERT_EQ(l.wait_for(std::chrono::seconds(90)), 0) << slurp(dir + "/l.log");
  ASSERT_EQ(f.wait_for(std::chrono::seconds(30)), 0) << slurp(dir + "/f.log");
  emu.signal(SIGTERM);
  (void)emu.wait_for(std::chrono::seconds(10));

  const auto j = nlohmann::json::parse(slurp(dir + "/leader/summary.json"));
  ASSERT_TRUE(j.contains("input")) << j.dump();
  const auto& in = j["input"];
  EXPECT_EQ(in["device"], "spacemouse");
  EXPECT_GE(in["engagements"].get<int>(), 2);  // pressed, and pressed again after the reconnect
  EXPECT_GE(in["losses"].get<int>(), 1);       // the daemon's drop
  EXPECT_EQ(in["connects"].get<int>(), 2);
  EXPECT_GT(in["engaged_s"].get<double>(), 0.5);

  const std::string csv = slurp(dir + "/leader/log.csv");
  const auto x = column(csv, "r_X_x"), y = column(csv, "r_X_y");
  ASSERT_GT(x.size(), 100u);
  double x_max = x.front();
  for (double v : x) x_max = std::max(x_max, v);
  EXPECT_GT(x_max - x.front(), 0.1);  // pushed along +x with the dead-man held
  EXPECT_LT(x_max - x.front(),
            0.5 + 0.05);  // never past the workspace box (start +- 0.5 m) by more than the spring's give
  double y_span = 0.0;
  for (double v : y) y_span = std::max(y_span, std::abs(v - y.front()));
  EXPECT_LT(y_span, 0.05);  // the other axes were not commanded
}
