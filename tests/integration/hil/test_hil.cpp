// Hardware in the loop: teleop_follower --plant hardware closes its loop through the
// pneumatic-board emulator (pty, the firmware's board.c) and its NatNet stream, driven by a
// simulated teleop_leader over Cyclone DDS, with its sync error within a stated margin of the
// same session on --plant sim. Also: a rig that cannot start is reported as unavailable.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "proc.hpp"

namespace {

using teleop::test::load_json;
using teleop::test::Proc;
using teleop::test::slurp;
using std::chrono::seconds;

const std::string kLeader = TELEOP_LEADER_EXE;
const std::string kFollower = TELEOP_FOLLOWER_EXE;
const std::string kEmulator = TELEOP_PNEUMATIC_EMULATOR;
const std::string kRoot = TELEOP_SOURCE_DIR;
const std::string kScenario = kRoot + "/sim/scenarios/planar_rtsbt_exp.yaml";  // 3 segments = the rig's
const std::string kDuration = "10";  // the operator's first move (target [0, 0.3] from 5 s) and 5 s of it
// Margins over the --plant sim run, see the comment at the assertions and docs/hil.md.
constexpr double kRmsMargin = 0.08;
constexpr double kMaxMargin = 0.15;

std::vector<std::string> node(const std::string& exe, int domain, const std::string& log,
                              std::vector<std::string> extra = {}) {
  std::vector<std::string> a{exe,        "--config", kScenario,  "--dds",         "cyclonedds", "--domain",
                             std::to_string(domain), "--log", log, "--duration", kDuration, "--no-plots",
                             "--peer-timeout", "30", "--hold-timeout", "1", "--late-margin", "1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Min and max of one column of a node's log.csv.
std::pair<double, double> column_range(const std::string& csv, const std::string& name) {
  std::istringstream in(slurp(csv));
  std::string line, cell;
  std::getline(in, line);
  std::istringstream h(line);
  int col = -1;
  for (int i = 0; std::getline(h, cell, ','); ++i)
    if (cell == name) col = i;
  double lo = 1e9, hi = -1e9;
  while (col >= 0 && std::getline(in, line)) {
    std::istringstream r(line);
    for (int i = 0; std::getline(r, cell, ','); ++i)
      if (i == col) {
        lo = std::min(lo, std::stod(cell));
        hi = std::max(hi, std::stod(cell));
      }
  }
  return {lo, hi};
}

struct Session {
  int leader_rc = -2, follower_rc = -2;
  nlohmann::json follower;
};

Session run_session(const std::string& dir, int domain, const std::vector<std::string>& plant) {
  Session r;
  Proc f(node(kFollower, domain, dir + "/f", plant), dir + "/f.log");
  Proc l(node(kLeader, domain, dir + "/l"), dir + "/l.log");
  r.follower_rc = f.wait_for(seconds(40));
  r.leader_rc = l.wait_for(seconds(10));
  if (std::filesystem::exists(dir + "/f/summary.json")) r.follower = load_json(dir + "/f/summary.json");
  return r;
}

// The emulated rig (docs/bridge.md): stiffness set to the scenario's true k (0.75 Nm/rad) so
// that the emulator and the simulated plant agree at steady state; the shipped calibration
// (torque -> duty) does not depend on k. Segment length 0.125 m as planar3_exp.
std::vector<std::string> emulator(const std::string& link, std::uint16_t port) {
  return {kEmulator, "--link", link, "--segments", "3", "--segment-length", "0.125", "--stiffness", "0.75",
          "--boot-delay-ms", "200", "--natnet", "--natnet-port", std::to_string(port), "--rate", "120",
          "--noise", "0.0001", "--duration-s", "60"};
}

TEST(HardwareInTheLoop, FollowerClosesItsLoopThroughBothEmulatorsWithBoundedSyncError) {
  const std::string dir = teleop::test::fresh_dir("hil");
  const Session sim = run_session(dir + "/sim", 81, {"--plant", "sim"});
  ASSERT_EQ(sim.follower_rc, 0) << slurp(dir + "/sim/f.log");

  const std::string link = dir + "/pneumatic";
  const auto port = static_cast<std::uint16_t>(20000 + ::getpid() % 10000);
  Proc emu(emulator(link, port), dir + "/emu.log");
  for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(link)) << slurp(dir + "/emu.log");
  const Session hw = run_session(dir + "/hw", 82,
                             {"--plant", "hardware", "--serial", link, "--natnet", "127.0.0.1:" + std::to_string(port)});
  ASSERT_EQ(hw.follower_rc, 0) << slurp(dir + "/hw/f.log");
  EXPECT_EQ(hw.leader_rc, 0) << slurp(dir + "/hw/l.log");

  const auto& hs = hw.follower["node"]["hardware"];
  EXPECT_TRUE(hs["link_ready"].get<bool>());
  EXPECT_EQ(hs["fault_bits"].get<int>(), 0);
  EXPECT_EQ(hs["failure"].get<std::string>(), "none");
  EXPECT_GT(hs["duty_frames_sent"].get<int>(), 500);  // 100 Hz for the whole session

  // The loop really closes through both emulators: the duties bend the segments and the motion
  // capture sees it (a follower left straight, or reading a frozen estimate, fails here).
  const auto [q_lo, q_hi] = column_range(dir + "/hw/f/log.csv", "s_q2");
  EXPECT_GT(q_hi - q_lo, 0.1) << "segment 2 curvature range [" << q_lo << ", " << q_hi << "] rad";

  const double sim_rms = sim.follower["sync_error_m"]["rms"].get<double>();
  const double hw_rms = hw.follower["sync_error_m"]["rms"].get<double>();
  const double sim_max = sim.follower["sync_error_m"]["max"].get<double>();
  const double hw_max = hw.follower["sync_error_m"]["max"].get<double>();
  std::printf("sync error rms: sim %.4f m, hardware %.4f m; max: sim %.4f m, hardware %.4f m; holds %d\n", sim_rms,
              hw_rms, sim_max, hw_max, hw.follower["node"]["holds"].get<int>());
  // Stated tolerance (docs/hil.md): the emulated rig's torque saturates at 0.9 Nm while the law,
  // tuned for the simulated actuator, asks for several Nm, and the plant is 5x slower
  // (80 ms pressure + 250 ms curvature lag + 20 ms dead time) with +-0.03 rad hysteresis. The
  // loop then chatters around the leader: measured rms 0.027-0.056 m vs 0.015-0.016 m for sim.
  // The margin bounds that chatter (an unstable loop, or one holding most of the time, exceeds it).
  EXPECT_LT(hw_rms, sim_rms + kRmsMargin);
  EXPECT_LT(hw_max, sim_max + kMaxMargin);
}

TEST(HardwareInTheLoop, RigLostMidSessionHoldsThenEndsWithExitCode7NamingTheCause) {
  const std::string dir = teleop::test::fresh_dir("hil-lost");
  const std::string link = dir + "/pneumatic";
  const auto port = static_cast<std::uint16_t>(20000 + (::getpid() + 5000) % 10000);
  Proc emu(emulator(link, port), dir + "/emu.log");
  for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(link)) << slurp(dir + "/emu.log");
  Proc f(node(kFollower, 84, dir + "/f", {"--plant", "hardware", "--serial", link, "--natnet", "127.0.0.1:" + std::to_string(port)}),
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
