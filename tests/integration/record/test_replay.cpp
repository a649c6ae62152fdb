// teleop_replay as a process: a recording made by teleop_record goes back onto DDS with its
// values, in order, with seq continuing across loop passes and stamps on the replay's clock;
// filters and windows choose what goes out; a recorded leader session drives a live follower
// along the trajectory of the original run.
#include <gtest/gtest.h>

#include "record_support.hpp"
#include "teleop/record/mcap_reader.hpp"
#include "teleop/record/mcap_writer.hpp"
#include "teleop/transport/raw_capture.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

namespace {

namespace rec = teleop::record;
using namespace teleop::test;

const std::string kReplay = TELEOP_REPLAY_EXE;
const std::string kLeader = TELEOP_LEADER_EXE;
const std::string kFollower = TELEOP_FOLLOWER_EXE;
const std::string kScenarios = TELEOP_SOURCE_DIR "/sim/scenarios/";

// Domains of their own (the recorder's tests take 100-199, the nodes' 63-98).
int domain(int k) { return 200 + (::getpid() % 7) * 4 + k; }

std::optional<nlohmann::json> replay_summary(const std::string& log) {
  std::istringstream in(slurp(log));
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line.front() == '{' && line.find("\"passes\"") != std::string::npos)
      return nlohmann::json::parse(line);
  return std::nullopt;
}

// The recorded leader states of a file, in log-time order, with their log times.
struct Recorded {
  std::vector<tp::TaskSpaceState> states;
  std::vector<std::uint64_t> log_ns;
  std::uint64_t first_log_ns{0};  // of any message: where the replay's --start counts from
};
Recorded read_recorded(const std::string& file) {
  rec::McapReader r;
  EXPECT_TRUE(r.open(file).ok);
  Recorded out;
  if (r.statistics()) out.first_log_ns = r.statistics()->message_start_time;
  rec::MessageFilter f;
  f.topics = {tp::topics::kLeaderState};
  auto cur = r.messages(f);
  rec::MessageView m;
  while (cur.next(m)) {
    tp::TaskSpaceState s;
    EXPECT_TRUE(tp::decode_cdr(m.data, s));
    out.states.push_back(s);
    out.log_ns.push_back(m.log_time_ns);
  }
  return out;
}

// An in-process subscriber of the leader's state: what a live node would get.
struct Subscriber {
  Subscriber(int d, const tp::QosProfile& qos)
      : p([&] {
          tp::ParticipantOptions o;
          o.vendor = tp::Vendor::cyclonedds;  // the other vendor than the replay: interop on the way
          o.domain_id = d;
          o.name = "test_replay_sub";
          return o;
        }()),
        state(p.make_reader<tp::TaskSpaceState>(tp::topics::kLeaderState, qos.at(tp::kQosState),
                                                tp::ReaderOptions{{}, false, {}},
                                                [this](const tp::TaskSpaceState& s) {
                                                  std::lock_guard l(m);
                                                  got.push_back(s);
                                                })),
        monitor(p.make_reader<tp::MonitorReport>(tp::topics::kLeaderMonitor, qos.at(tp::kQosMonitor))) {}
  std::vector<tp::TaskSpaceState> take() {
    std::lock_guard l(m);
    return got;
  }
  std::mutex m;
  std::vector<tp::TaskSpaceState> got;
  tp::Participant p;
  tp::Reader<tp::TaskSpaceState> state;
  tp::Reader<tp::MonitorReport> monitor;
};

class TeleopReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fresh_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    qos_file = write_test_qos(dir);
    qos = tp::load_qos_profile(qos_file);
  }
  // 300 leader states 1 ms apart and their announce, recorded from Fast DDS on domain(0).
  std::string make_recording() {
    const std::string out = dir + "/in.mcap";
    Proc r({kRecord, "--dds", "fastdds", "--domain", std::to_string(domain(0)), "--qos", qos_file, "--out", out},
           dir + "/record.log");
    Publisher pub(tp::Vendor::fastdds, domain(0), qos);
    EXPECT_TRUE(wait_for_log(dir + "/record.log", std::string("matched ") + tp::topics::kLeaderState, 20s));
    EXPECT_TRUE(pub.state.wait_for_match(10s));
    // Stamps on the wall clock, as a node's: the replay keeps each stamp's age at its log time.
    EXPECT_TRUE(pub.announce.write(make_announce(7)));
    for (std::uint64_t k = 1; k <= 300; ++k) {
      tp::TaskSpaceState s = make_state(k, 7);
      s.stamp_ns = realtime_ns();
      EXPECT_TRUE(pub.state.write(s));
      std::this_thread::sleep_for(1ms);
    }
    std::this_thread::sleep_for(300ms);
    r.signal(SIGINT);
    EXPECT_EQ(r.wait_for(20s), 0) << slurp(dir + "/record.log");
    return out;
  }
  std::string dir, qos_file;
  tp::QosProfile qos;
};

TEST_F(TeleopReplay, WindowRateAndLoopsPublishTheRecordedValuesWithSeqContinuingAndFreshStamps) {
  const std::string in = make_recording();
  const Recorded all = read_recorded(in);
  ASSERT_EQ(all.states.size(), 300u);
  // The window [50 ms, 150 ms) after the first message (the announce), as the replay computes it.
  std::vector<tp::TaskSpaceState> window;
  std::vector<std::uint64_t> window_log;
  for (std::size_t i = 0; i < all.states.size(); ++i) {
    const std::uint64_t dt = all.log_ns[i] - all.first_log_ns;
    if (dt >= 50'000'000 && dt < 150'000'000) {
      window.push_back(all.states[i]);
      window_log.push_back(all.log_ns[i]);
    }
  }
  ASSERT_GT(window.size(), 20u);

  Subscriber sub(domain(1), qos);
  const std::int64_t t0 = realtime_ns();
  Proc p({kReplay, in, "--domain", std::to_string(domain(1)), "--qos", qos_file, "--topic", tp::topics::kLeaderState,
          "--rate", "2", "--loop", "2", "--start", "0.05", "--end", "0.15", "--wait-match", "10"},
         dir + "/replay.log");
  ASSERT_EQ(p.wait_for(60s), 0) << slurp(dir + "/replay.log");
  std::this_thread::sleep_for(300ms);
  const auto s = replay_summary(dir + "/replay.log");
  ASSERT_TRUE(s) << slurp(dir + "/replay.log");
  EXPECT_EQ((*s)["passes"], 2);
  EXPECT_EQ((*s)["stopped"], "end");
  EXPECT_EQ((*s)["published"].get<std::size_t>(), 2 * window.size());
  ASSERT_EQ((*s)["channels"].size(), 1u) << "--topic publishes only that topic";

  const auto got = sub.take();
  ASSERT_EQ(got.size(), 2 * window.size()) << "reliable, matched before the first message: nothing may be lost";
  tp::MonitorReport mr;
  EXPECT_FALSE(sub.monitor.try_take(mr)) << "a topic outside --topic was published";
  const std::int64_t t1 = realtime_ns();
  for (std::size_t i = 0; i < got.size(); ++i) {
    const tp::TaskSpaceState& want = window[i % window.size()];
    EXPECT_EQ(got[i].x, want.x) << "sample " << i;
    EXPECT_EQ(got[i].storage, want.storage) << "sample " << i;
    EXPECT_EQ(got[i].session_id, want.session_id);
    if (i > 0) {
      EXPECT_GT(got[i].seq, got[i - 1].seq) << "seq must keep increasing into the second pass, sample " << i;
    }
    EXPECT_GE(got[i].stamp_ns, t0) << "stamps are moved onto the replay's clock";
    EXPECT_LE(got[i].stamp_ns, t1);
  }
  EXPECT_EQ(got[window.size()].seq, got[window.size() - 1].seq + 1) << "pass 2 continues at last + 1";
  EXPECT_EQ((*s)["channels"][0]["seq_rebased"], 1);
  // Each stamp keeps its recorded age (log - stamp); the log times' spacing is halved by --rate 2.
  // (Integers: a double near 1.8e18 ns has a 256 ns step.)
  auto age = [&](std::size_t i) { return static_cast<std::int64_t>(window_log[i]) - window[i].stamp_ns; };
  for (std::size_t i = 1; i < window.size(); ++i) {
    const auto want = static_cast<std::int64_t>(window_log[i] - window_log[0]) / 2 - (age(i) - age(0));
    EXPECT_LE(std::llabs(got[i].stamp_ns - got[0].stamp_ns - want), 1) << "sample " << i;
  }

  // --no-restamp: the recorded stamps unchanged.
  Subscriber sub2(domain(2), qos);
  Proc p2({kReplay, in, "--domain", std::to_string(domain(2)), "--qos", qos_file, "--side", "leader", "--end", "0.02",
           "--no-restamp", "--wait-match", "10", "-q"},
          dir + "/replay2.log");
  ASSERT_EQ(p2.wait_for(60s), 0) << slurp(dir + "/replay2.log");
  std::this_thread::sleep_for(300ms);
  const auto got2 = sub2.take();
  ASSERT_FALSE(got2.empty());
  for (std::size_t i = 0; i < got2.size(); ++i) EXPECT_EQ(got2[i], all.states[i]) << "sample " << i;
}

TEST_F(TeleopReplay, BadSelectionsAreRefusedWithTheReasonAndUndecodableSamplesCounted) {
  // A relay recording: the same topic from two domains; the second's only message is not CDR.
  const std::string file = dir + "/relay.mcap";
  {
    rec::McapWriter w;
    ASSERT_TRUE(w.open(file).ok);
    const auto sid = w.add_schema(tp::wire_type_name(tp::WireType::task_space_state), std::string("module teleop {};"));
    for (int d : {0, 1}) {
      const std::map<std::string, std::string> meta = {{"dds_topic", tp::topics::kLeaderState},
                                                       {"dds_type", tp::wire_type_name(tp::WireType::task_space_state)},
                                                       {"domain", std::to_string(d)},
                                                       {"qos_class", tp::kQosState}};
      const auto cid = w.add_channel("fastdds/d" + std::to_string(d) + "/" + tp::topics::kLeaderState, sid.value, meta);
      const std::vector<std::uint8_t> junk = {0x00, 0x01, 0x00, 0x00, 0xde, 0xad};
      ASSERT_TRUE(w.write(cid.value, 1, 1'000'000'000ULL + static_cast<std::uint64_t>(d), 0, junk).ok);
    }
    ASSERT_TRUE(w.close().ok);
  }
  auto run = [&](const std::vector<std::string>& extra, const std::string& name) {
    std::vector<std::string> a = {kReplay, file, "--domain", std::to_string(domain(3)), "--wait-match", "0", "-q"};
    a.insert(a.end(), extra.begin(), extra.end());
    Proc p(a, dir + "/" + name + ".log");
    return p.wait_for(30s);
  };
  EXPECT_EQ(run({}, "both"), 2);
  EXPECT_NE(slurp(dir + "/both.log").find("recorded from domains 0 and 1"), std::string::npos)
      << slurp(dir + "/both.log");
  EXPECT_EQ(run({"--topic", "rt/teleop/nonsense"}, "topic"), 2);
  EXPECT_NE(slurp(dir + "/topic.log").find("rt/teleop/leader/state"), std::string::npos)
      << "the error lists what is there";
  EXPECT_EQ(run({"--from-domain", "1", "--start", "5"}, "window"), 2);
  EXPECT_NE(slurp(dir + "/window.log").find("is empty"), std::string::npos) << slurp(dir + "/window.log");
  ASSERT_EQ(run({"--from-domain", "1"}, "one"), 0) << slurp(dir + "/one.log");
  const auto s = replay_summary(dir + "/one.log");
  ASSERT_TRUE(s);
  EXPECT_EQ((*s)["channels"][0]["decode_failures"], 1);
  EXPECT_EQ((*s)["published"], 0);
  { std::ofstream(dir + "/not.mcap") << "not an mcap file"; }
  Proc p({kReplay, dir + "/not.mcap", "-q"}, dir + "/not.log");
  EXPECT_EQ(p.wait_for(30s), 1);
  Proc h({kReplay, "--help"}, dir + "/help.log");
  EXPECT_EQ(h.wait_for(30s), 0);
  EXPECT_NE(slurp(dir + "/help.log").find("Examples:"), std::string::npos);
}

// Follower trajectory columns (s_X_*) of a node log, by time.
std::map<long, std::vector<double>> follower_tips(const std::string& csv) {
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  std::vector<std::string> cols;
  {
    std::stringstream h(line);
    for (std::string c; std::getline(h, c, ',');) cols.push_back(c);
  }
  std::map<long, std::vector<double>> out;
  while (std::getline(f, line)) {
    std::stringstream r(line);
    std::vector<double> tip;
    long t_ms = -1;
    std::size_t i = 0;
    for (std::string v; std::getline(r, v, ','); ++i) {
      if (i == 0)
        t_ms = std::lround(std::stod(v) * 1e3);
      else if (i < cols.size() && cols[i].rfind("s_X_", 0) == 0)
        tip.push_back(std::stod(v));
    }
    out[t_ms] = tip;
  }
  return out;
}

// The use the tool is for: a recorded leader session drives a fresh follower. With a playout
// buffer at the constant delay, the follower takes each leader state at the same instant in both
// runs, so its trajectory is the original's up to samples that miss their playout deadline.
TEST_F(TeleopReplay, RecordedLeaderSessionDrivesALiveFollowerAlongTheOriginalTrajectory) {
  const std::string scenario = kScenarios + "planar_rtsbt_exp.yaml";
  auto node = [&](const std::string& exe, int d, const std::string& log) {
    return std::vector<std::string>{
        exe,     "--config", scenario,     "--dds", "fastdds",    "--domain",  std::to_string(d),
        "--log", log,        "--duration", "2",     "--no-plots", "--playout", "--peer-timeout",
        "40"};
  };
  // The recorder can match the leader's writer late (DDS discovery, about one run in three
  // here) and miss the stream's start; a replay of such a file starts mid-session. Retry then.
  const std::string in = dir + "/orig.mcap";
  bool complete = false;
  for (int attempt = 0; attempt < 4 && !complete; ++attempt) {
    Proc r({kRecord, "--dds", "fastdds", "--domain", std::to_string(domain(0)), "--out", in, "--topic",
            tp::topics::kLeaderState, "--topic", tp::topics::kLeaderAnnounce, "--topic", tp::topics::kLeaderMonitor},
           dir + "/record.log");
    ASSERT_TRUE(wait_for_log(dir + "/record.log", "subscribed on", 20s));
    std::filesystem::remove_all(dir + "/f1");
    Proc f(node(kFollower, domain(0), dir + "/f1"), dir + "/f1.log");
    Proc l(node(kLeader, domain(0), dir + "/l1"), dir + "/l1.log");
    ASSERT_EQ(l.wait_for(90s), 0) << slurp(dir + "/l1.log");
    ASSERT_EQ(f.wait_for(30s), 0) << slurp(dir + "/f1.log");
    r.signal(SIGINT);
    ASSERT_EQ(r.wait_for(20s), 0) << slurp(dir + "/record.log");
    const Recorded got = read_recorded(in);
    complete = !got.states.empty() && got.states.front().seq == 1;
  }
  ASSERT_TRUE(complete) << "the recorder missed the start of the leader's stream in every attempt";

  Proc f(node(kFollower, domain(1), dir + "/f2"), dir + "/f2.log");
  Proc p({kReplay, in, "--side", "leader", "--domain", std::to_string(domain(1)), "--wait-match", "20"},
         dir + "/replay.log");
  ASSERT_EQ(p.wait_for(90s), 0) << slurp(dir + "/replay.log");
  ASSERT_EQ(f.wait_for(30s), 0) << slurp(dir + "/f2.log");
  const auto fs = load_json(dir + "/f2/summary.json");
  EXPECT_EQ(fs["node"]["holds"].get<int>(), 0) << "the replayed stream is fresh and complete: " << fs["node"].dump();

  const auto a = follower_tips(dir + "/f1/log.csv");
  const auto b = follower_tips(dir + "/f2/log.csv");
  std::size_t common = 0;
  double max_diff = 0, max_tip = 0;
  for (const auto& [t, tip] : a) {
    const auto it = b.find(t);
    if (it == b.end() || it->second.size() != tip.size()) continue;
    ++common;
    double d2 = 0, n2 = 0;
    for (std::size_t k = 0; k < tip.size(); ++k) {
      d2 += (tip[k] - it->second[k]) * (tip[k] - it->second[k]);
      n2 += tip[k] * tip[k];
    }
    max_diff = std::max(max_diff, std::sqrt(d2));
    max_tip = std::max(max_tip, std::sqrt(n2));
  }
  EXPECT_GE(common, 190u) << "2 s logged at 100 Hz by both followers";
  EXPECT_GT(max_tip, 0.1);
  // Measured: 1e-5 m (a host stall that makes a sample miss its playout deadline costs more).
  EXPECT_LT(max_diff, 1e-3) << "the replayed session moved the follower elsewhere";
}

}  // namespace
