// Hardware in the loop: teleop_follower --plant hardware closes its loop through the
// pneumatic-board emulator (pty, the firmware's board.c) driving the scenario's PCC plant, and
// its NatNet stream, driven by a simulated teleop_leader over Cyclone DDS; it tracks as the
// same session on --plant sim does, within a stated tolerance. Also: a rig that is lost mid
// session ends it naming the cause, and a rig that cannot start is reported as unavailable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "hil_support.hpp"
#include "proc.hpp"
#include "teleop/testing/free_port.hpp"

namespace {

using std::chrono::seconds;
using teleop::test::load_json;
using teleop::test::Proc;
using teleop::test::slurp;

const std::string kLeader = TELEOP_LEADER_EXE;
const std::string kFollower = TELEOP_FOLLOWER_EXE;
const std::string kDuration = "10";  // the operator's first move (target [0, 0.3] from 5 s) and 5 s of it
constexpr int kRows = 1000;          // 10 s of log rows at the scenario's 100 Hz
// Stated tolerance (docs/hil.md), hardware run against the sim run of the same session, with
// margin over the worst of 13 runs (3 beside three busy loops, 2 beside a build; 100 ms host
// stalls). The tip comparison is the looser one: with no operator force (0-5 s) the leader and
// follower pair is neutrally stable, so a disturbance on the rig shifts both and the shift stays
// (once: 15 mm at 2.2 s, tip rms 9.5 mm), while the sync error hardly changes.
constexpr double kSyncRmsTol = 0.003;  // |rms sync error (hw) - rms sync error (sim)| [m]; seen <= 1.1 mm
constexpr double kTipRmsTol = 0.012;   // rms over t of |X_s,hw(t) - X_s,sim(t)| [m]; seen 4.1-9.5 mm
constexpr double kTipMaxTol = 0.030;   // max over t of the same [m]; seen 9-19 mm

std::vector<std::string> node(const std::string& exe, int domain, const std::string& log,
                              std::vector<std::string> extra = {}) {
  return teleop::test::hil::node_args(exe, domain, log, kDuration, extra);
}

struct Row {
  double sync_error = 0, sx = 0, sy = 0;  // follower tip X_s
};

// One session's rows by grid time (10 ms), from BOTH nodes' log.csv. Each node writes a row when
// the peer's sample for an instant meets its own, so which node logs an instant depends on which
// loop ran first in that millisecond; the union covers the session, either log alone may not.
std::map<long, Row> session_rows(const std::string& dir) {
  std::map<long, Row> out;
  for (const char* side : {"/l/log.csv", "/f/log.csv"}) {
    std::istringstream in(slurp(dir + side));
    std::string line, cell;
    std::getline(in, line);
    std::istringstream h(line);
    std::map<std::string, int> col;
    for (int i = 0; std::getline(h, cell, ','); ++i) col[cell] = i;
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::istringstream r(line);
      while (std::getline(r, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
      if (v.size() < col.size()) continue;
      out[std::lround(v[static_cast<std::size_t>(col["t"])] * 100)] =
          Row{v[static_cast<std::size_t>(col["sync_error"])], v[static_cast<std::size_t>(col["s_X_x"])],
              v[static_cast<std::size_t>(col["s_X_y"])]};
    }
  }
  return out;
}

double rms_sync(const std::map<long, Row>& rows) {
  double s = 0;
  for (const auto& [t, r] : rows) s += r.sync_error * r.sync_error;
  return rows.empty() ? 0.0 : std::sqrt(s / static_cast<double>(rows.size()));
}

struct Session {
  int leader_rc = -2, follower_rc = -2;
  nlohmann::json follower;
  std::map<long, Row> rows;
};

Session run_session(const std::string& dir, int domain, const std::vector<std::string>& plant) {
  Session r;
  Proc f(node(kFollower, domain, dir + "/f", plant), dir + "/f.log");
  Proc l(node(kLeader, domain, dir + "/l"), dir + "/l.log");
  r.follower_rc = f.wait_for(seconds(40));
  r.leader_rc = l.wait_for(seconds(10));
  if (std::filesystem::exists(dir + "/f/summary.json")) r.follower = load_json(dir + "/f/summary.json");
  r.rows = session_rows(dir);
  return r;
}

std::vector<std::string> emulator(const std::string& link, std::uint16_t port) {
  return teleop::test::hil::emulator_args(link, port, 60);
}

TEST(HardwareInTheLoop, RigTracksAsTheSimulatedPlantDoesWithinTheStatedTolerance) {
  const std::string dir = teleop::test::fresh_dir("hil");
  const Session sim = run_session(dir + "/sim", 81, {"--plant", "sim"});
  ASSERT_EQ(sim.follower_rc, 0) << slurp(dir + "/sim/f.log");

  const std::string link = dir + "/pneumatic";
  const auto port = teleop::testing::free_udp_port();
  Proc emu(emulator(link, port), dir + "/emu.log");
  for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(link)) << slurp(dir + "/emu.log");
  const Session hw = run_session(
      dir + "/hw", 82, {"--plant", "hardware", "--serial", link, "--natnet", "127.0.0.1:" + std::to_string(port)});
  emu.signal(SIGTERM);  // prints its step cost and lateness
  (void)emu.wait_for(seconds(5));
  std::printf("%s", slurp(dir + "/emu.log").c_str());
  ASSERT_EQ(hw.follower_rc, 0) << slurp(dir + "/hw/f.log") << slurp(dir + "/emu.log");
  EXPECT_EQ(hw.leader_rc, 0) << slurp(dir + "/hw/l.log");

  const auto& hs = hw.follower["node"]["hardware"];
  EXPECT_TRUE(hs["link_ready"].get<bool>());
  EXPECT_EQ(hs["fault_bits"].get<int>(), 0);
  EXPECT_EQ(hs["failure"].get<std::string>(), "none");
  EXPECT_GT(hs["duty_frames_sent"].get<int>(), 500);  // 100 Hz for the whole session

  // Both sessions logged most instants (92-100 % seen; a host stall costs some), so the figures
  // below cover the whole 10 s.
  ASSERT_GT(sim.rows.size(), static_cast<std::size_t>(0.8 * kRows)) << "sim rows";
  ASSERT_GT(hw.rows.size(), static_cast<std::size_t>(0.8 * kRows)) << "hardware rows";

  // The follower tip, instant by instant, on the rig and in simulation.
  double sum_sq = 0, tip_max = 0, y_lo = 1e9, y_hi = -1e9, straight_sq = 0;
  int common = 0;
  for (const auto& [t, h] : hw.rows) {
    y_lo = std::min(y_lo, h.sy);
    y_hi = std::max(y_hi, h.sy);
    const auto it = sim.rows.find(t);
    if (it == sim.rows.end()) continue;
    const double d = std::hypot(h.sx - it->second.sx, h.sy - it->second.sy);
    sum_sq += d * d;
    tip_max = std::max(tip_max, d);
    // Reference: a follower left straight (tip [0, 0.375]) against the sim follower.
    straight_sq += std::pow(std::hypot(it->second.sx, it->second.sy - 0.375), 2);
    ++common;
  }
  ASSERT_GT(common, static_cast<int>(0.7 * kRows));
  const double tip_rms = std::sqrt(sum_sq / common);
  const double sim_rms = rms_sync(sim.rows), hw_rms = rms_sync(hw.rows);
  std::printf(
      "sync error rms: sim %.2f mm, hardware %.2f mm (|diff| %.2f mm, tolerance %.1f); follower tip hw vs sim: "
      "rms %.2f mm (tolerance %.1f), max %.2f mm (tolerance %.1f), over %d instants; a straight follower: "
      "rms %.2f mm; holds %d\n",
      sim_rms * 1e3, hw_rms * 1e3, std::abs(hw_rms - sim_rms) * 1e3, kSyncRmsTol * 1e3, tip_rms * 1e3, kTipRmsTol * 1e3,
      tip_max * 1e3, kTipMaxTol * 1e3, common, std::sqrt(straight_sq / common) * 1e3,
      hw.follower["node"]["holds"].get<int>());
  // The loop really closes through both emulators: the duties bend the arm and the motion
  // capture sees it (the operator pulls the tip from y = 0.375 to ~0.32 m).
  EXPECT_GT(y_hi - y_lo, 0.03) << "hardware follower tip y range [" << y_lo << ", " << y_hi << "] m";
  EXPECT_EQ(hw.follower["node"]["holds"].get<int>(), 0) << "the rig held (stale motion capture or board)";
  // Stated tolerance (docs/hil.md, with the measured spread). What remains is the rig's
  // measurement and command path (120 Hz motion capture with noise and an alpha-beta velocity,
  // 100 Hz duties with a slew limit, the cubic calibration's ~0.01 Nm misfit, 0.01 Nm of torque
  // play), not the plant, which is the same. A follower left straight is ~31 mm rms away.
  EXPECT_LT(std::abs(hw_rms - sim_rms), kSyncRmsTol);
  EXPECT_LT(tip_rms, kTipRmsTol);
  EXPECT_LT(tip_max, kTipMaxTol);
}

TEST(HardwareInTheLoop, RigLostMidSessionHoldsThenEndsWithExitCode7NamingTheCause) {
  const std::string dir = teleop::test::fresh_dir("hil-lost");
  const std::string link = dir + "/pneumatic";
  const auto port = teleop::testing::free_udp_port();
  Proc emu(emulator(link, port), dir + "/emu.log");
  for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(link)) << slurp(dir + "/emu.log");
  Proc f(node(kFollower, 84, dir + "/f",
              {"--plant", "hardware", "--serial", link, "--natnet", "127.0.0.1:" + std::to_string(port)}),
         dir + "/f.log");
  Proc l(node(kLeader, 84, dir + "/l"), dir + "/l.log");
  for (int i = 0; i < 1500 && slurp(dir + "/f.log").find("compatible") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(seconds(3));  // past the 1.1 s pre-roll, into the session
  emu.signal(SIGKILL);                      // board unplugged and motion capture gone at once
  EXPECT_EQ(f.wait_for(seconds(20)), 7) << slurp(dir + "/f.log");
  const std::string log = slurp(dir + "/f.log");
  EXPECT_TRUE(log.find("motion capture stale") != std::string::npos ||
              log.find("pneumatic board not ready") != std::string::npos)
      << log;
  const auto j = load_json(dir + "/f/summary.json");
  EXPECT_GE(j["node"]["holds"].get<int>(), 1);  // held first (stale_fail_s = 1 s), then ended
  l.signal(SIGTERM);
}

TEST(HardwareInTheLoop, AbsentBoardIsReportedUnavailableWithExitCode5) {
  const std::string dir = teleop::test::fresh_dir("hil-absent");
  Proc f(node(kFollower, 83, dir + "/f",
              {"--plant", "hardware", "--serial", dir + "/no-such-port", "--natnet", "127.0.0.1:1"}),
         dir + "/f.log");
  EXPECT_EQ(f.wait_for(seconds(30)), 5);
  EXPECT_NE(slurp(dir + "/f.log").find("not available"), std::string::npos) << slurp(dir + "/f.log");
}

}  // namespace
