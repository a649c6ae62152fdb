// The distributed nodes as real processes: leader (Fast DDS) and follower (Cyclone DDS)
// through teleop_delay, compared with teleop_sim; leader loss and resynchronisation;
// refusal of an incompatible peer; rejection of bad samples; the emulator's statistics.
// Each test uses its own DDS domains so the tests can run in parallel.
#include <gtest/gtest.h>

#include <cmath>
#include <ctime>

#include "proc.hpp"
#include "session_args.hpp"

namespace {

using std::chrono::seconds;
using teleop::test::load_json;
using teleop::test::Proc;

const std::string kLeader = teleop::test::kLeaderExe;
const std::string kFollower = teleop::test::kFollowerExe;
const std::string kDelay = teleop::test::kDelayExe;
const std::string kRoot = teleop::test::kRoot;
const std::string kSim = TELEOP_SIM_EXE;
const std::string kInject = TELEOP_INJECT_EXE;
const std::string kScenario = teleop::test::kScenario;
using teleop::test::node;
using teleop::test::relay;

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Generous safety margins: on a loaded 2-core machine the relay can stall for 100+ ms, and this
// test is about the numbers agreeing with (unsupervised) teleop_sim, not about the hold logic
// (tested below) nor the supervisor, which rightly degrades a session whose samples arrive late
// (test_node_monitors.cpp): its actions are not applied here.
const std::vector<std::string> kTolerant = {"--hold-timeout", "2", "--late-margin", "2", "--observe-only"};

// Tolerance of the comparison with teleop_sim. The spatial closed loop is chaotic in the phi
// angles (docs/control.md): teleop_sim itself, started 1e-15 apart, gives a 12 s sync error rms
// of 0.41-0.96 m (12 starts). A node run, whose sample timing differs by fractions of a ms, is
// one more draw from that spread, so it is compared with the range of an ensemble of sims
// started k * 1e-15 apart, widened by 10 % + 2 cm for what the network adds (~0.1-1 ms on the
// 0.3 / 0.4 s delays, the follower's loop phase up to 0.5 ms off the leader's grid, overrun
// ticks caught up with the late tick's torque held).
void expect_close_to_sim(const nlohmann::json& node_s, const std::vector<nlohmann::json>& sims) {
  for (const char* k : {"rms", "max", "final"}) {
    const double a = node_s["sync_error_m"][k].get<double>();
    double lo = 1e9, hi = -1e9;
    for (const auto& s : sims) {
      lo = std::min(lo, s["sync_error_m"][k].get<double>());
      hi = std::max(hi, s["sync_error_m"][k].get<double>());
    }
    EXPECT_GE(a, 0.9 * lo - 0.02) << "sync_error_m." << k << " below the sims' range [" << lo << ", " << hi << "]";
    EXPECT_LE(a, 1.1 * hi + 0.02) << "sync_error_m." << k << " above the sims' range [" << lo << ", " << hi << "]";
  }
}

std::vector<nlohmann::json> run_sim(const std::string& dir, const std::string& duration, int starts = 8) {
  std::vector<nlohmann::json> out;
  for (int k = 0; k < starts; ++k) {
    char q0[160];
    std::snprintf(q0, sizeof q0, "follower.q0=[%.17g, -0.5235987755982988, 0.2617993877991494, 0.5235987755982988]",
                  0.5235987755982988 * (1.0 + k * 1e-15));
    const std::string out_dir = dir + "/sim" + std::to_string(k);
    Proc sim({kSim, "--scenario", kScenario, "--out", out_dir, "--set", "duration_s=" + duration, "--set", q0,
              "--no-plots", "-q"},
             dir + "/sim.log");
    EXPECT_EQ(sim.wait_for(seconds(60)), 0);
    out.push_back(load_json(out_dir + "/summary.json"));
  }
  return out;
}

TEST(NodesThroughRelay, FollowerSummaryAgreesWithTeleopSim) {
  const std::string dir = teleop::test::fresh_dir("agree");
  const std::string dur = "12";
  teleop::test::run_through_relay(dir, "dissertation.yaml", 61, 62, dur, kTolerant, dir + "/delay.json");
  ASSERT_FALSE(HasFatalFailure());
  const auto fs = load_json(dir + "/f/summary.json");
  const auto ss = run_sim(dir, dur);
  expect_close_to_sim(fs, ss);
  // The delays the follower measured are the profile's (plus the DDS hops).
  EXPECT_NEAR(fs["node"]["one_way_delay_s"]["p50"].get<double>(), 0.3, 0.005);
  const auto ls = load_json(dir + "/l/summary.json");
  EXPECT_NEAR(ls["node"]["one_way_delay_s"]["p50"].get<double>(), 0.4, 0.005);
  EXPECT_GT(fs["node"]["rows"]["written"].get<int>(), 10000);
  // The passivity observer's E_in crossed the relay in TaskSpaceState.energy_in (both vendors):
  // what the follower last received is the leader's E_in of 0.3 s before the end, so at most
  // the leader's final value, and the observer ran (it only observes: passivity not enabled).
  const auto& fp = fs["monitor"]["passivity"];
  const auto& lp = ls["monitor"]["passivity"];
  EXPECT_GT(fp["peer_energy_in_J"].get<double>(), 0.0) << fp.dump();
  EXPECT_LE(fp["peer_energy_in_J"].get<double>(), lp["energy_in_J"].get<double>() + 1e-12) << lp.dump();
  EXPECT_GT(lp["peer_energy_in_J"].get<double>(), 0.0) << lp.dump();
  EXPECT_EQ(fp["active_steps"].get<int>(), 0);
}

TEST(NodesThroughRelay, AcrossTwoNetworkNamespaces) {
  const std::string dir = teleop::test::fresh_dir("netns");
  const std::string tag = std::to_string(getpid() % 10000);
  const std::string nl = "tnl" + tag, nf = "tnf" + tag;
  auto sh = [](const std::string& c) { return std::system(c.c_str()); };
  if (sh("ip netns add " + nl + " 2>/dev/null && ip netns add " + nf + " 2>/dev/null") != 0) {
    sh("ip netns del " + nl + " 2>/dev/null; ip netns del " + nf + " 2>/dev/null");
    GTEST_SKIP() << "cannot create network namespaces here (needs root and CONFIG_NET_NS)";
  }
  struct Cleanup {
    std::string a, b;
    ~Cleanup() { std::system(("ip netns del " + a + " 2>/dev/null; ip netns del " + b + " 2>/dev/null").c_str()); }
  } cleanup{nl, nf};
  const std::string vl = "vl" + tag, vf = "vf" + tag;
  ASSERT_EQ(sh("ip link add " + vl + " netns " + nl + " type veth peer name " + vf + " netns " + nf), 0);
  ASSERT_EQ(sh("ip -n " + nl + " addr add 10.231.0.1/24 dev " + vl + " && ip -n " + nl + " link set " + vl +
               " up multicast on && ip -n " + nl + " link set lo up multicast on"),
            0);
  ASSERT_EQ(sh("ip -n " + nf + " addr add 10.231.0.2/24 dev " + vf + " && ip -n " + nf + " link set " + vf +
               " up multicast on && ip -n " + nf + " link set lo up multicast on"),
            0);
  auto in_ns = [](const std::string& ns, std::vector<std::string> argv) {
    argv.insert(argv.begin(), {"ip", "netns", "exec", ns});
    return argv;
  };
  const std::string dur = "10";
  // The relay runs beside the leader; its follower-side participant reaches the follower over the veth.
  Proc d(in_ns(nl, relay("dissertation.yaml", 63, 64, dir + "/delay.json")), dir + "/delay.log");
  Proc f(in_ns(nf, node(kFollower, "cyclonedds", 64, dir + "/f", dur, kTolerant)), dir + "/f.log");
  Proc l(in_ns(nl, node(kLeader, "fastdds", 63, dir + "/l", dur, kTolerant)), dir + "/l.log");
  ASSERT_EQ(l.wait_for(seconds(90)), 0) << teleop::test::slurp(dir + "/l.log");
  ASSERT_EQ(f.wait_for(seconds(30)), 0) << teleop::test::slurp(dir + "/f.log");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_for(seconds(10)), 0);
  expect_close_to_sim(load_json(dir + "/f/summary.json"), run_sim(dir, dur));
}

// On the planar rig scenario (4.6, T 0.04 s): the spatial follower's phi chatter (docs/control.md)
// moves its tip at up to 3 m/s even while it holds still, which would hide a jump on resync.
TEST(LeaderLoss, FollowerHoldsWithinBoundThenResyncsWithoutJump) {
  const std::string dir = teleop::test::fresh_dir("loss");
  const std::string planar = teleop::test::kRoot + "/sim/scenarios/planar_rtsbt_exp.yaml";
  const double hold_timeout = 0.3, t_r = 0.02, resync_speed = 0.1;
  Proc d(relay("short.yaml", 65, 66, dir + "/delay.json"), dir + "/delay.log");
  // The follower's supervisor returns to run recover_clear_s + 0.5 s (sync settle) after the new
  // leader's samples flow; only then does the gate resync (0.5 s instead of the default 2 s clear).
  Proc f(node(kFollower, "cyclonedds", 66, dir + "/f", "24",
              {"--hold-timeout", "0.3", "--resync-speed", "0.1", "--late-margin", "1", "--set",
               "monitor.supervisor.recover_clear_s=0.5"},
              planar),
         dir + "/f.log");
  std::int64_t kill_ns = 0;
  {
    Proc l1(node(kLeader, "fastdds", 65, dir + "/l1", "24", {}, planar), dir + "/l1.log");
    // Kill at session time ~7 s (handshake, the preroll of 1 + 0.04 + 0.04 s, then 7 s): inside the
    // operator's first push (5-15 s), so the new leader (at rest) starts away from the held follower.
    for (int i = 0; i < 1500 && teleop::test::slurp(dir + "/f.log").find("leader compatible") == std::string::npos; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(1080 + 7000));
    kill_ns = realtime_ns();
    l1.signal(SIGKILL);
    l1.wait_for(seconds(5));
  }
  std::this_thread::sleep_for(seconds(2));
  Proc l2(node(kLeader, "fastdds", 65, dir + "/l2", "6", {}, planar), dir + "/l2.log");
  EXPECT_EQ(l2.wait_for(seconds(60)), 0) << teleop::test::slurp(dir + "/l2.log");
  f.signal(SIGTERM);  // the follower holds, then exits cleanly
  EXPECT_EQ(f.wait_for(seconds(20)), 0) << teleop::test::slurp(dir + "/f.log");
  const auto fs = load_json(dir + "/f/summary.json");
  const auto& ev = fs["node"]["mode_changes"];
  // The first hold after the kill: peer silent, entered within T_r + hold timeout of the kill.
  // Stated bound: T_r + hold_timeout + one tick; the slack below covers scheduling on a loaded VM.
  const nlohmann::json* hold = nullptr;
  for (const auto& e : ev)
    if (e["to"] == "hold" && e["realtime_ns"].get<std::int64_t>() > kill_ns) {
      hold = &e;
      break;
    }
  ASSERT_NE(hold, nullptr) << fs["node"].dump(1);
  EXPECT_EQ((*hold)["cause"], "peer_silent");
  const double after_kill_s = static_cast<double>((*hold)["realtime_ns"].get<std::int64_t>() - kill_ns) * 1e-9;
  EXPECT_LE(after_kill_s, t_r + hold_timeout + 0.001 + 0.25);
  EXPECT_GE(after_kill_s, hold_timeout);  // not before the silence was long enough
  // The new leader was taken up through a resync ramp, which finished, and no jump happened.
  bool resynced = false, back_to_run = false;
  for (const auto& e : ev) {
    if (e["realtime_ns"].get<std::int64_t>() <= kill_ns) continue;
    resynced = resynced || e["to"] == "resync";
    back_to_run = back_to_run || (resynced && e["to"] == "run" && e["cause"] == "resync_done");
  }
  EXPECT_TRUE(resynced);
  EXPECT_TRUE(back_to_run);
  EXPECT_GE(fs["node"]["peer_streams"].get<int>(), 2);
  // Bounded follower velocity while resynchronising: the reference moves at 0.1 m/s; the tip
  // stays within a small multiple of it (the disturbance (4.24) adds its own motion).
  EXPECT_LE(fs["node"]["max_tip_speed_m_s"]["resync"].get<double>(), 5 * resync_speed);
  // The second leader's stream ended before the follower's SIGTERM: the follower ends in hold.
  EXPECT_EQ(ev.back()["to"], "hold");
}

// Two machines without a common time source, stood in for by a leader whose clock runs 250 ms
// ahead (--clock-shift-ms): with --clock-sync it measures the offset to the follower's clock
// through the relay's ideal clock link and runs the session on it, so both sides see the
// profile's true delays (20 / 30 ms) and reject nothing. Without the correction the follower
// would see 270 ms, far beyond Tbar 0.04 s + the late margin, and reject every sample.
TEST(ClockSync, LeaderWithAClockOffRunsTheSessionOnTheFollowersClock) {
  const std::string dir = teleop::test::fresh_dir("clock");
  const std::string planar = teleop::test::kRoot + "/sim/scenarios/planar_rtsbt_exp.yaml";
  Proc d(relay("short.yaml", 96, 97, dir + "/delay.json"), dir + "/delay.log");
  Proc f(node(kFollower, "cyclonedds", 97, dir + "/f", "4", {}, planar), dir + "/f.log");
  Proc l(node(kLeader, "fastdds", 96, dir + "/l", "4", {"--clock-sync", "--clock-shift-ms", "250"}, planar),
         dir + "/l.log");
  ASSERT_EQ(l.wait_for(seconds(60)), 0) << teleop::test::slurp(dir + "/l.log");
  ASSERT_EQ(f.wait_for(seconds(30)), 0) << teleop::test::slurp(dir + "/f.log");
  const auto ls = load_json(dir + "/l/summary.json");
  const auto fs = load_json(dir + "/f/summary.json");
  const auto& c = ls["node"]["clock"];
  ASSERT_TRUE(c["sync"].get<bool>()) << c.dump();
  // Within the estimate's own uncertainty (half its best round trip + drift) plus 1 ms for the
  // relay's hops, which a two-way method sees only as a possible asymmetry.
  EXPECT_NEAR(c["offset_s"].get<double>(), 0.25, c["uncertainty_s"].get<double>() + 1e-3) << c.dump();
  EXPECT_GE(fs["node"]["clock"]["answered"].get<int>(), 4);
  // The delays as configured (short.yaml) plus the transport's hops, not shifted by 250 ms.
  const double f_ow = fs["node"]["one_way_delay_s"]["p50"].get<double>();
  const double l_ow = ls["node"]["one_way_delay_s"]["p50"].get<double>();
  EXPECT_GT(f_ow, 0.020 - 1e-3);
  EXPECT_LT(f_ow, 0.020 + 0.010);
  EXPECT_GT(l_ow, 0.030 - 1e-3);
  EXPECT_LT(l_ow, 0.030 + 0.010);
  EXPECT_EQ(fs["node"]["rejects"]["too_late"].get<int>(), 0);
  EXPECT_EQ(ls["node"]["rejects"]["too_late"].get<int>(), 0);
  EXPECT_EQ(ls["node"]["rejects"]["queue_full"].get<int>(), 0);  // the states before the sync are not session rejects
  EXPECT_LT(fs["sync_error_m"]["rms"].get<double>(), 0.05);      // and it tracks (sim: 0.017 m over 4 s)
  d.signal(SIGTERM);
}

// A direct link (delay ~0.1 ms, below a period): a peer's sample often arrives before this
// node's own tick of the same instant. It must wait for that tick, not be lost: both summaries
// then cover nearly every instant (before, which node logged an instant depended on which loop
// ran first that millisecond, and either log held 1-99 % of them).
TEST(DirectLink, BothNodesLogNearlyEveryInstantWhateverTheLoopsPhase) {
  const std::string dir = teleop::test::fresh_dir("direct");
  const std::string planar = teleop::test::kRoot + "/sim/scenarios/planar_rtsbt_exp.yaml";
  Proc f(node(kFollower, "cyclonedds", 98, dir + "/f", "4", {}, planar), dir + "/f.log");
  Proc l(node(kLeader, "fastdds", 98, dir + "/l", "4", {}, planar), dir + "/l.log");
  ASSERT_EQ(l.wait_for(seconds(60)), 0) << teleop::test::slurp(dir + "/l.log");
  ASSERT_EQ(f.wait_for(seconds(30)), 0) << teleop::test::slurp(dir + "/f.log");
  std::uint64_t peer_first = 0;
  for (const char* side : {"/l", "/f"}) {
    const auto node = load_json(dir + side + "/summary.json")["node"];
    const auto& rows = node["rows"];
    // 4000 instants; the last few tens of ms have no peer sample before the peer stopped, and a
    // host stall of up to 100 ms can cost its instants (samples beyond the late margin).
    EXPECT_GE(rows["written"].get<int>(), 3800) << side << " " << rows.dump();
    peer_first += node["peer_first"]["kept"].get<std::uint64_t>();
    EXPECT_EQ(node["peer_first"]["overflow"].get<int>(), 0) << side;
  }
  EXPECT_GT(peer_first, 0u);  // the case this pins down did happen
}

TEST(Handshake, IncompatiblePeerIsRefusedNamingTheMismatch) {
  const std::string dir = teleop::test::fresh_dir("incompat");
  Proc f(node(kFollower, "cyclonedds", 67, dir + "/f", "5", {"--set", "gains.lambda=1.2"}), dir + "/f.log");
  Proc l(node(kLeader, "fastdds", 67, dir + "/l", "5"), dir + "/l.log");
  EXPECT_EQ(l.wait_for(seconds(45)), 3);
  EXPECT_EQ(f.wait_for(seconds(45)), 3);
  EXPECT_NE(teleop::test::slurp(dir + "/l.log").find("lambda: ours 1.4, peer 1.2"), std::string::npos)
      << teleop::test::slurp(dir + "/l.log");
  EXPECT_NE(teleop::test::slurp(dir + "/f.log").find("refused leader: incompatible session: lambda"), std::string::npos)
      << teleop::test::slurp(dir + "/f.log");
}

TEST(Handshake, NoPeerEndsWithExitCode4) {
  const std::string dir = teleop::test::fresh_dir("nopeer");
  Proc f({kFollower, "--config", kScenario, "--domain", "68", "--peer-timeout", "1", "--no-plots"}, dir + "/f.log");
  EXPECT_EQ(f.wait_for(seconds(30)), 4);
}

TEST(Handshake, HardwarePlantIsReportedUnavailable) {
  const std::string dir = teleop::test::fresh_dir("hw");
  Proc f({kFollower, "--config", kScenario, "--plant", "hardware"}, dir + "/f.log");
  EXPECT_EQ(f.wait_for(seconds(30)), 5);
  EXPECT_NE(teleop::test::slurp(dir + "/f.log").find("not available"), std::string::npos);
}

TEST(Validation, BadSamplesAreRejectedAndCountedByReason) {
  const std::string dir = teleop::test::fresh_dir("bad");
  Proc f(node(kFollower, "cyclonedds", 69, dir + "/f", "4", {"--hold-timeout", "2"}), dir + "/f.log");
  Proc inj({kInject, "--mode", "leader-bad", "--config", kScenario, "--dds", "fastdds", "--domain", "69", "--seconds",
            "9", "--bad", "5"},
           dir + "/inject.log");
  EXPECT_EQ(inj.wait_for(seconds(60)), 0) << teleop::test::slurp(dir + "/inject.log");
  EXPECT_EQ(f.wait_for(seconds(30)), 0) << teleop::test::slurp(dir + "/f.log");
  const auto r = load_json(dir + "/f/summary.json")["node"]["rejects"];
  EXPECT_EQ(r["non_finite"].get<int>(), 5) << r.dump();
  EXPECT_EQ(r["out_of_range"].get<int>(), 5) << r.dump();
  EXPECT_EQ(r["duplicate_seq"].get<int>(), 5) << r.dump();
  EXPECT_EQ(r["too_late"].get<int>(), 5) << r.dump();
}

TEST(DelayEmulator, LossAndDelayStatisticsMatchTheProfile) {
  const std::string dir = teleop::test::fresh_dir("emu");
  Proc d({kDelay, "--profile", kRoot + "/deploy/profiles/lossy.yaml", "--leader-domain", "70", "--follower-domain",
          "71", "--json", dir + "/delay.json", "-q", "--seed", "11"},
         dir + "/delay.log");
  Proc inj({kInject, "--mode", "stream", "--dds", "fastdds", "--domain", "70", "--dds2", "cyclonedds", "--domain2",
            "71", "--seconds", "10"},
           dir + "/inject.log");
  EXPECT_EQ(inj.wait_for(seconds(60)), 0) << teleop::test::slurp(dir + "/inject.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  d.signal(SIGTERM);
  ASSERT_EQ(d.wait_for(seconds(10)), 0);
  const auto j = load_json(dir + "/delay.json");
  const nlohmann::json *l2f = nullptr, *f2l = nullptr;
  for (const auto& c : j["channels"]) {
    if (c["channel"] == "state leader->follower") l2f = &c;
    if (c["channel"] == "state follower->leader") f2l = &c;
  }
  ASSERT_TRUE(l2f && f2l);
  for (const auto* c : {l2f, f2l}) {
    const double n = (*c)["sent"].get<double>();
    ASSERT_GT(n, 5000);
    // Loss within 4 binomial standard deviations of the configured (stationary) rate.
    const double p = (*c)["configured"]["loss_rate"].get<double>();
    const double sd = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR((*c)["loss_rate"].get<double>(), p, 4 * sd + 0.01 * (c == f2l)) << c->dump();
  }
  // Scheduled delays. Reordering allowed (follower->leader, normal jitter): the mean is the
  // configured one, to 0.5 ms. Order kept (leader->follower, uniform jitter): releases are
  // clamped behind earlier ones, which can only lengthen delays, and the clamp is counted.
  EXPECT_NEAR((*f2l)["scheduled_delay_s"]["mean"].get<double>(), (*f2l)["configured"]["mean_delay_s"].get<double>(),
              5e-4);
  const double l2f_mean = (*l2f)["scheduled_delay_s"]["mean"].get<double>();
  const double l2f_cfg = (*l2f)["configured"]["mean_delay_s"].get<double>();
  EXPECT_GE(l2f_mean, l2f_cfg - 5e-4);
  EXPECT_LE(l2f_mean, l2f_cfg + 3e-3);
  EXPECT_GT((*l2f)["order_clamped"].get<int>(), 0);
  // Uniform jitter [0, 10] ms on 50 ms: every scheduled delay inside [50, 60] ms.
  EXPECT_LE((*l2f)["scheduled_delay_s"]["max"].get<double>(), 0.060 + 1e-9);
  // Duplication on the way back: about 2 % of the delivered samples.
  const double dup = (*f2l)["duplicated"].get<double>() / ((*f2l)["sent"].get<double>());
  EXPECT_NEAR(dup, 0.02, 0.01);
}

}  // namespace
