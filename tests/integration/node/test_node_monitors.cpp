// The nodes' monitors, supervisor and playout as real processes: leader (Fast DDS) and follower
// (Cyclone DDS) through teleop_delay. Under the dissertation's delays the monitors report no
// dissipation or bound violation; when the leader->follower delay grows beyond Tbar_r the
// follower's supervisor leaves run on the late-sample rate within a stated time.
#include <gtest/gtest.h>

#include <fstream>

#include "proc.hpp"
#include "session_args.hpp"

namespace {

using teleop::test::load_json;

// A loaded 2-core machine can stall the relay for 100+ ms: these tests are about the monitors,
// not about the hold on silence (test_nodes.cpp pins that).
// The operator pushes from t = 5 s: the ultimate bound to check is Cor. 4.1.2's (with forces).
const std::vector<std::string> kTolerant = {
    "--hold-timeout", "2", "--late-margin", "2", "--set", "monitor.bound.with_forces=true"};

std::vector<std::string> csv_header(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> h;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) h.push_back(c);
  return h;
}

bool has(const std::vector<std::string>& h, const std::string& c) {
  return std::find(h.begin(), h.end(), c) != h.end();
}

// A relay profile (deploy/profiles format) with the given state links; announce undelayed,
// monitor reports with the state's base delays.
void write_profile(const std::string& path, const std::string& state_l2f, const std::string& state_f2l) {
  std::ofstream p(path);
  p << "name: test\nseed: 1\ntopics:\n"
       "  state:\n"
       "    qos: {reliability: best_effort, durability: volatile, history: keep_last, depth: 4, deadline_ms: 50, "
       "liveliness: automatic, lease_ms: 1000}\n"
       "    leader_to_follower: "
    << state_l2f
    << "\n"
       "    follower_to_leader: "
    << state_f2l
    << "\n"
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

TEST(NodeMonitors, DissertationDelaysGiveNoDissipationOrBoundViolation) {
  const std::string dir = teleop::test::fresh_dir("monitors");
  const std::string dur = "10";
  // Observe only: the claim is about the checks, which must run the whole session; supervised, a
  // start-up stall of this shared machine can hold the node (no checked windows) for a while.
  std::vector<std::string> opts = kTolerant;
  opts.push_back("--observe-only");
  teleop::test::run_through_relay(dir, "dissertation.yaml", 75, 76, dur, opts);
  ASSERT_FALSE(HasFatalFailure());
  for (const char* side : {"f", "l"}) {
    const auto s = load_json(dir + "/" + side + "/summary.json");
    const auto& m = s["monitor"];
    SCOPED_TRACE(side);
    EXPECT_EQ(m["model"], "nominal");
    EXPECT_FALSE(m["supervised"].get<bool>());
    EXPECT_GT(m["assembled"].get<int>(), 5000) << m.dump(1);
    EXPECT_GT(m["dissipation_windows"].get<int>(), 100) << m.dump(1);
    // Zero when every sample arrived within Tbar (the theorem's premise). On this shared machine
    // stalls deliver some samples late (delays up to 0.5 s seen against 0.3 / 0.4 s); the premise
    // is then broken and a window may fail (seen once: 1 of 9988 windows, ratio 1.025): allowed up
    // to 0.1 % of the windows, and only then.
    if (m["late_samples"].get<int>() == 0) {
      EXPECT_EQ(m["dissipation_violations"].get<int>(), 0) << m.dump(1);
    } else {
      EXPECT_LE(m["dissipation_windows_violated"].get<double>(), 1e-3 * m["dissipation_windows"].get<double>())
          << m.dump(1);
    }
    EXPECT_EQ(m["bound_violations"].get<int>(), 0) << m.dump(1);
    EXPECT_GT(m["v1_max"].get<double>(), 0.0);
    // sync -> run once the peer is there. Later transitions are not asserted: on this shared
    // machine the relay and the senders' loops stall at times and deliver samples late (the
    // late-sample rate then degrades the session, rightly); late_samples counts them.
    ASSERT_GE(m["mode_changes"].size(), 1u) << m.dump(1);
    EXPECT_EQ(m["mode_changes"][0]["to"], "run");
    EXPECT_EQ(m["mode_changes"][0]["cause"], "peer_ready");
    EXPECT_GT(s["node"]["monitor_reports"]["peer_received"].get<int>(), 50);  // ~10 Hz for ~10 s
    EXPECT_EQ(s["node"]["supervisor"].get<std::string>().find("core/monitor Supervisor observing"), 0u);
    const auto h = csv_header(dir + "/" + side + "/log.csv");
    for (const char* c : {"V_1", "V_2", "mode_r", "mode_s", "lambda"}) EXPECT_TRUE(has(h, c)) << c;
  }
}

TEST(NodeMonitors, LeaderToFollowerDelayBeyondTbarMakesTheFollowerLeaveRun) {
  const std::string dir = teleop::test::fresh_dir("late");
  // The relay's k-th leader state sample gets trace entry k: 300 ms (= Tbar_r) for 8 s of the
  // leader's stream, then +0.5 ms per sample (no gap in arrivals) up to 380 ms, held.
  // The leader's stream starts its preroll (1 s + Tbar_r + Tbar_s = 1.7 s) before session t = 0,
  // so sample 8000 carries t = 6.3 s. --delay-uncertainty 0.03 rides through the ordinary stalls of
  // this shared machine: the first sample above Tbar_r + 30 ms is sample 8060 (t = 6.36 s), arriving
  // at about t = 6.69 s on the follower.
  {
    std::ofstream tr(dir + "/ramp.txt");
    for (int k = 0; k < 8000; ++k) tr << "300\n";
    for (int k = 1; k <= 160; ++k) tr << 300.0 + 0.5 * k << "\n";
  }
  write_profile(dir + "/late.yaml", "{trace: {file: ramp.txt, loop: false}}", "{delay_ms: 400}");
  const std::string dur = "9";
  std::vector<std::string> opts = kTolerant;
  opts.insert(opts.end(), {"--delay-uncertainty", "0.03"});
  teleop::test::run_through_relay(dir, dir + "/late.yaml", 77, 78, dur, opts);
  ASSERT_FALSE(HasFatalFailure());
  const auto fs = load_json(dir + "/f/summary.json");
  const auto& m = fs["monitor"];
  EXPECT_GE(fs["node"]["one_way_delay_s"]["max"].get<double>(), 0.37);
  EXPECT_EQ(fs["node"]["supervisor"].get<std::string>().find("core/monitor Supervisor (applied"), 0u);
  EXPECT_GT(m["late_samples"].get<int>(), 1000) << m.dump(1);
  EXPECT_GT(m["precondition_violations"].get<int>(), 1000) << m.dump(1);
  // After the first late arrival (~6.69 s) the follower's supervisor leaves run on the late-sample
  // rate (5 % of the 1000-sample window = the 50th late sample, ~75 ms later) or the precondition,
  // and goes to hold when half the window is late (~7.3 s). Stated bounds: a departure from run
  // (if it was in run at the ramp) within [6.55, 7.1] s; hold on late_rate within [6.55, 8.3] s.
  std::string mode_at_ramp = "sync";
  const nlohmann::json* left = nullptr;
  const nlohmann::json* hold = nullptr;
  for (const auto& e : m["mode_changes"]) {
    const double ts = e["t_s"].get<double>();
    if (ts < 6.3) mode_at_ramp = e["to"];
    if (ts >= 6.3 && !left && e["from"] == "run") left = &e;
    if (ts >= 6.3 && !hold && e["to"] == "hold") hold = &e;
  }
  if (mode_at_ramp == "hold") {
    GTEST_SKIP() << "the machine was too loaded: the follower was already in hold on late samples "
                    "before the ramp (delays beyond Tbar + 30 ms from stalls); nothing to observe. "
                 << m.dump(1);
  }
  if (mode_at_ramp == "run") {
    ASSERT_NE(left, nullptr) << m.dump(1);
    EXPECT_TRUE((*left)["cause"] == "late_rate" || (*left)["cause"] == "precondition") << left->dump();
    EXPECT_GE((*left)["t_s"].get<double>(), 6.55) << left->dump();
    EXPECT_LE((*left)["t_s"].get<double>(), 7.1) << left->dump();
  }
  ASSERT_NE(hold, nullptr) << m.dump(1);
  EXPECT_EQ((*hold)["cause"], "late_rate") << hold->dump();
  EXPECT_GE((*hold)["t_s"].get<double>(), 6.55) << hold->dump();
  EXPECT_LE((*hold)["t_s"].get<double>(), 8.3) << hold->dump();
  // Every sample stays late: the follower ends in hold (the supervisor's actions applied).
  EXPECT_EQ(m["final_mode"]["follower"], "hold") << m.dump(1);
}

// --playout: the delay the law sees is the constant Tbar_i, whatever the link's jitter.
TEST(NodePlayout, JitteredLinkReachesTheLawAtTheConstantTbar) {
  const std::string dir = teleop::test::fresh_dir("playout");
  write_profile(dir + "/jitter.yaml", "{delay_ms: 260, jitter: {kind: uniform, min_ms: 0, max_ms: 30}}",
                "{delay_ms: 360, jitter: {kind: uniform, min_ms: 0, max_ms: 30}}");
  std::vector<std::string> opts = kTolerant;
  opts.push_back("--playout");
  teleop::test::run_through_relay(dir, dir + "/jitter.yaml", 79, 80, "6", opts);
  ASSERT_FALSE(HasFatalFailure());
  for (const auto& [side, tbar] : {std::pair{"f", 0.3}, std::pair{"l", 0.4}}) {
    SCOPED_TRACE(side);
    const auto s = load_json(dir + "/" + side + "/summary.json");
    const auto& pl = s["node"]["playout"];
    ASSERT_TRUE(pl.is_object()) << s["node"].dump(1);
    EXPECT_EQ(pl["tbar_s"].get<double>(), tbar);
    EXPECT_GT(pl["received"].get<int>(), 5000);
    // The network's delay is Tbar - 40 .. Tbar - 10 ms (median ~Tbar - 25 ms)...
    EXPECT_LT(s["node"]["one_way_delay_s"]["p50"].get<double>(), tbar - 0.01);
    // ...the law's is Tbar (the newest sample at or before now - Tbar: up to one period more).
    EXPECT_NEAR(pl["effective_delay_s"]["p50"].get<double>(), tbar + 0.0005, 0.001) << pl.dump(1);
    EXPECT_LT(pl["late"].get<double>(), 0.1 * pl["received"].get<double>()) << pl.dump(1);
  }
}

}  // namespace
