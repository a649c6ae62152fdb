// The nodes' monitors and supervisor as real processes: leader (Fast DDS) and follower
// (Cyclone DDS) through teleop_delay. Under the dissertation's delays the monitors report no
// dissipation or bound violation; when the leader->follower delay grows beyond Tbar_r the
// follower's supervisor leaves run on the late-sample rate within a stated time.
#include <gtest/gtest.h>

#include <fstream>

#include "proc.hpp"

namespace {

using teleop::test::load_json;
using teleop::test::Proc;
using std::chrono::seconds;

const std::string kLeader = TELEOP_LEADER_EXE;
const std::string kFollower = TELEOP_FOLLOWER_EXE;
const std::string kDelay = TELEOP_DELAY_EXE;
const std::string kRoot = TELEOP_SOURCE_DIR;
const std::string kScenario = kRoot + "/sim/scenarios/spatial_rtsbt.yaml";

std::vector<std::string> relay(const std::string& profile_path, int ld, int fd) {
  return {kDelay, "--profile", profile_path, "--leader-domain", std::to_string(ld), "--leader-dds", "fastdds",
          "--follower-domain", std::to_string(fd), "--follower-dds", "cyclonedds", "-q"};
}

std::vector<std::string> node(const std::string& exe, const std::string& dds, int domain, const std::string& log,
                              const std::string& duration, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{exe, "--config", kScenario, "--dds", dds, "--domain", std::to_string(domain),
                             "--log", log, "--duration", duration, "--no-plots", "--peer-timeout", "40"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// A loaded 2-core machine can stall the relay for 100+ ms: these tests are about the monitors,
// not about the hold on silence (test_nodes.cpp pins that).
// The operator pushes from t = 5 s: the ultimate bound to check is Cor. 4.1.2's (with forces).
const std::vector<std::string> kTolerant = {"--hold-timeout", "2", "--late-margin", "2", "--set",
                                            "monitor.bound.with_forces=true"};

std::vector<std::string> csv_header(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> h;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) h.push_back(c);
  return h;
}

bool has(const std::vector<std::string>& h, const std::string& c) { return std::find(h.begin(), h.end(), c) != h.end(); }

TEST(NodeMonitors, DissertationDelaysGiveNoDissipationOrBoundViolation) {
  const std::string dir = teleop::test::fresh_dir("monitors");
  const std::string dur = "10";
  Proc d(relay(kRoot + "/deploy/profiles/dissertation.yaml", 71, 72), dir + "/delay.log");
  Proc f(node(kFollower, "cyclonedds", 72, dir + "/f", dur, kTolerant), dir + "/f.log");
  Proc l(node(kLeader, "fastdds", 71, dir + "/l", dur, kTolerant), dir + "/l.log");
  ASSERT_EQ(l.wait_for(seconds(60)), 0) << teleop::test::slurp(dir + "/l.log");
  ASSERT_EQ(f.wait_for(seconds(30)), 0) << teleop::test::slurp(dir + "/f.log");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_for(seconds(10)), 0);
  for (const char* side : {"f", "l"}) {
    const auto s = load_json(dir + "/" + side + "/summary.json");
    const auto& m = s["monitor"];
    SCOPED_TRACE(side);
    EXPECT_EQ(m["model"], "nominal");
    EXPECT_TRUE(m["supervised"].get<bool>());
    EXPECT_GT(m["assembled"].get<int>(), 5000) << m.dump(1);
    EXPECT_GT(m["dissipation_windows"].get<int>(), 100) << m.dump(1);
    EXPECT_EQ(m["dissipation_violations"].get<int>(), 0) << m.dump(1);
    EXPECT_EQ(m["bound_violations"].get<int>(), 0) << m.dump(1);
    EXPECT_GT(m["v1_max"].get<double>(), 0.0);
    // sync -> run once the peer is there. Later transitions are not asserted: on this shared
    // machine the relay and the senders' loops stall at times and deliver samples late (the
    // late-sample rate then degrades the session, rightly); late_samples counts them.
    ASSERT_GE(m["mode_changes"].size(), 1u) << m.dump(1);
    EXPECT_EQ(m["mode_changes"][0]["to"], "run");
    EXPECT_EQ(m["mode_changes"][0]["cause"], "peer_ready");
    EXPECT_GT(s["node"]["monitor_reports"]["peer_received"].get<int>(), 50);  // ~10 Hz for ~10 s
    EXPECT_EQ(s["node"]["supervisor"].get<std::string>().find("core/monitor Supervisor"), 0u);
    const auto h = csv_header(dir + "/" + side + "/log.csv");
    for (const char* c : {"V_1", "V_2", "mode_r", "mode_s", "lambda"}) EXPECT_TRUE(has(h, c)) << c;
  }
}

TEST(NodeMonitors, LeaderToFollowerDelayBeyondTbarMakesTheFollowerLeaveRun) {
  const std::string dir = teleop::test::fresh_dir("late");
  // The relay's k-th leader state sample gets trace entry k: 300 ms (= Tbar_r) for 8 s of the
  // leader's stream, then +0.5 ms per sample (no gap in arrivals) up to 380 ms, held.
  // The leader's stream starts its preroll (1 s + Tbar_r + Tbar_s = 1.7 s) before session t = 0,
  // so sample 8000 carries t = 6.3 s and the first one above Tbar_r + 2 ms (the default delay
  // uncertainty) arrives at about t = 6.6 s on the follower.
  {
    std::ofstream tr(dir + "/ramp.txt");
    for (int k = 0; k < 8000; ++k) tr << "300\n";
    for (int k = 1; k <= 160; ++k) tr << 300.0 + 0.5 * k << "\n";
  }
  {
    std::ofstream p(dir + "/late.yaml");
    p << "name: late\nseed: 1\ntopics:\n"
         "  state:\n"
         "    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, "
         "liveliness: automatic, lease_ms: 1000}\n"
         "    leader_to_follower: {trace: {file: ramp.txt, loop: false}}\n"
         "    follower_to_leader: {delay_ms: 400}\n"
         "  announce:\n"
         "    qos: {reliability: reliable, durability: transient_local, history: keep_last, depth: 1, "
         "deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}\n"
         "    leader_to_follower: {delay_ms: 0}\n"
         "    follower_to_leader: {delay_ms: 0}\n"
         "  monitor:\n"
         "    qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 16, "
         "deadline_ms: infinite, liveliness: automatic, lease_ms: 2000}\n"
         "    leader_to_follower: {delay_ms: 300}\n"
         "    follower_to_leader: {delay_ms: 400}\n";
  }
  const std::string dur = "9";
  Proc d(relay(dir + "/late.yaml", 73, 74), dir + "/delay.log");
  Proc f(node(kFollower, "cyclonedds", 74, dir + "/f", dur, kTolerant), dir + "/f.log");
  Proc l(node(kLeader, "fastdds", 73, dir + "/l", dur, kTolerant), dir + "/l.log");
  ASSERT_EQ(l.wait_for(seconds(60)), 0) << teleop::test::slurp(dir + "/l.log");
  ASSERT_EQ(f.wait_for(seconds(30)), 0) << teleop::test::slurp(dir + "/f.log");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_for(seconds(10)), 0);
  const auto fs = load_json(dir + "/f/summary.json");
  const auto& m = fs["monitor"];
  EXPECT_GE(fs["node"]["one_way_delay_s"]["max"].get<double>(), 0.37);
  EXPECT_EQ(fs["node"]["supervisor"].get<std::string>().find("core/monitor Supervisor (applied"), 0u);
  EXPECT_GT(m["late_samples"].get<int>(), 1000) << m.dump(1);
  EXPECT_GT(m["precondition_violations"].get<int>(), 1000) << m.dump(1);
  // After the ramp begins (sample 8000: t = 6.3 s; first late arrival ~6.6 s) the follower's
  // supervisor leaves run on the late-sample rate (5 % of the 1000-sample window = the 50th late
  // sample, ~75 ms after the first) or the precondition, and goes to hold when half the window
  // is late. Stated bounds: a departure from run (if it was in run) by t = 7.0 s; hold on
  // late_rate by t = 8.1 s. Not before: nothing of the kind after t = 6.3 s and before 6.55 s.
  // (A start-up stall of the shared machine may have degraded it before 6.3 s: then only the hold.)
  std::string mode_at_ramp = "sync";
  const nlohmann::json* left = nullptr;
  const nlohmann::json* hold = nullptr;
  for (const auto& e : m["mode_changes"]) {
    const double ts = e["t_s"].get<double>();
    if (ts < 6.3) mode_at_ramp = e["to"];
    if (ts >= 6.3 && !left && e["from"] == "run") left = &e;
    if (ts >= 6.3 && !hold && e["to"] == "hold") hold = &e;
  }
  if (mode_at_ramp == "run") {
    ASSERT_NE(left, nullptr) << m.dump(1);
    EXPECT_TRUE((*left)["cause"] == "late_rate" || (*left)["cause"] == "precondition") << left->dump();
    EXPECT_GE((*left)["t_s"].get<double>(), 6.55) << left->dump();
    EXPECT_LE((*left)["t_s"].get<double>(), 7.0) << left->dump();
  }
  ASSERT_NE(hold, nullptr) << m.dump(1);
  EXPECT_EQ((*hold)["cause"], "late_rate") << hold->dump();
  EXPECT_GE((*hold)["t_s"].get<double>(), 6.55) << hold->dump();
  EXPECT_LE((*hold)["t_s"].get<double>(), 8.1) << hold->dump();
  // Every sample stays late: the follower ends in hold (the supervisor's actions applied).
  EXPECT_EQ(m["final_mode"]["follower"], "hold") << m.dump(1);
}

}  // namespace
