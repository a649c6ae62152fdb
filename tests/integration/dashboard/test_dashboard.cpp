// teleop_dashboard as a process against in-process publishers of both vendors (the leader's domain
// on Cyclone writers, the follower's on Fast DDS writers): the page, Debian's Chart.js, the
// decimated frames the page draws, and the Foxglove WebSocket protocol with the samples' own bytes.
#include <gtest/gtest.h>

#include "../node/proc.hpp"
#include "../record/record_support.hpp"
#include "beast_client.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/raw_capture.hpp"
#include "teleop/transport/topics.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <ctime>
#include <fstream>
#include <regex>
#include <thread>

namespace {

using namespace std::chrono_literals;
namespace tp = teleop::transport;
using nlohmann::json;
using teleop::test::Proc;

const std::string kDashboard = TELEOP_DASHBOARD_EXE;
const std::string kChartJs = "/usr/share/javascript/chart.js/chart.min.js";
constexpr std::uint32_t kSession = 31;

// Two private domains per test process (ctest runs the cases in parallel): a pair of 10..39,
// a range no other test uses, held by a lock file for the life of the process.
int domain_leader() {
  static const int domain = [] {
    constexpr int kPairs = 15;
    for (int k = 0; k < kPairs; ++k) {
      const int d = 10 + 2 * ((::getpid() + k) % kPairs);
      const std::string lock = "/tmp/teleop_dashboard_test_domain_" + std::to_string(d) + ".lock";
      const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) return d;  // fd stays open: the lock lasts
      if (fd >= 0) ::close(fd);
    }
    return 10 + 2 * (::getpid() % kPairs);  // all taken: share one rather than fail
  }();
  return domain;
}
int domain_follower() { return domain_leader() + 1; }

using teleop::test::realtime_ns;  // record_support.hpp's

tp::TaskSpaceState make_state(tp::Role role, std::uint64_t seq) {
  tp::TaskSpaceState s;
  s.role = role;
  s.session_id = kSession;
  s.seq = seq;
  s.stamp_ns = realtime_ns();
  s.period_ns = 1'000'000;
  s.dim = 3;
  const double sign = role == tp::Role::leader ? 1.0 : -1.0;
  s.x = {0.25 * sign, 1e-3 * static_cast<double>(seq), 0.5 + sign * 1e-4 * static_cast<double>(seq)};
  s.xdot = {1.0, 2.0, 3.0};
  s.force = {0.5, -0.5, static_cast<double>(seq) / 3.0};
  for (std::size_t i = 0; i < s.storage.size(); ++i) s.storage[i] = 0.125 * static_cast<double>(i);
  s.storage_count = 8;
  s.energy_in = 0.01 * static_cast<double>(seq);
  return s;
}

tp::MonitorReport make_monitor(std::uint64_t seq) {
  tp::MonitorReport m;
  m.role = tp::Role::leader;
  m.session_id = kSession;
  m.seq = seq;
  m.stamp_ns = realtime_ns();
  m.mode = 1;  // run
  m.storage = {0.5 + 1e-3 * static_cast<double>(seq), 0.25, 0.1, 0.05, 2.0, 0.0, 3.0, 0.5};
  m.storage_count = 8;
  m.violation_count = 3;
  return m;
}

// What teleop_delay would put on each domain: a side's own state and monitor on its domain, the
// peer's state relayed onto it. Each sample's content is a function of its seq, so any received
// one can be checked exactly.
class Feeder {
 public:
  explicit Feeder(const tp::QosProfile& qos)
      : pl_(options(tp::Vendor::cyclonedds, domain_leader())),
        pf_(options(tp::Vendor::fastdds, domain_follower())),
        leader_(pl_.make_writer<tp::TaskSpaceState>(tp::topics::kLeaderState, qos.at(tp::kQosState))),
        follower_seen_by_leader_(
            pl_.make_writer<tp::TaskSpaceState>(tp::topics::kFollowerState, qos.at(tp::kQosState))),
        monitor_(pl_.make_writer<tp::MonitorReport>(tp::topics::kLeaderMonitor, qos.at(tp::kQosMonitor))),
        follower_(pf_.make_writer<tp::TaskSpaceState>(tp::topics::kFollowerState, qos.at(tp::kQosState))),
        leader_seen_by_follower_(pf_.make_writer<tp::TaskSpaceState>(tp::topics::kLeaderState, qos.at(tp::kQosState))) {
  }
  ~Feeder() { stop(); }

  [[nodiscard]] bool wait_for_match() const {
    return leader_.wait_for_match(20s) && follower_seen_by_leader_.wait_for_match(20s) &&
           monitor_.wait_for_match(20s) && follower_.wait_for_match(20s) &&
           leader_seen_by_follower_.wait_for_match(20s);
  }
  // Publishes seq 1, 2, ... (until `last`, 0: until stopped). The leader "misses" every tick
  // k % 100 == 50 (published nowhere) and the relay "loses" its k % 100 == 70 on the way to the
  // follower's domain; the follower's stream is complete.
  void start(std::uint64_t last = 0) {
    thread_ = std::thread([this, last] {
      for (std::uint64_t k = 1; !stop_.load() && (last == 0 || k <= last); ++k) {
        if (k % 100 != 50) {
          (void)leader_.write(make_state(tp::Role::leader, k));
          if (k % 100 != 70) (void)leader_seen_by_follower_.write(make_state(tp::Role::leader, k));
        }
        (void)follower_.write(make_state(tp::Role::follower, k));
        (void)follower_seen_by_leader_.write(make_state(tp::Role::follower, k));
        if (k % 10 == 0) (void)monitor_.write(make_monitor(k / 10));
        std::this_thread::sleep_for(1ms);
      }
    });
  }
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }

 private:
  static tp::ParticipantOptions options(tp::Vendor v, int domain) {
    tp::ParticipantOptions o;
    o.vendor = v;
    o.domain_id = domain;
    o.name = "test_dashboard_pub";
    return o;
  }
  tp::Participant pl_, pf_;
  tp::Writer<tp::TaskSpaceState> leader_, follower_seen_by_leader_;
  tp::Writer<tp::MonitorReport> monitor_;
  tp::Writer<tp::TaskSpaceState> follower_, leader_seen_by_follower_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

bool wait_for_log(const std::string& log, const std::string& what, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (teleop::test::slurp(log).find(what) != std::string::npos) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// The dashboard as a child process on a port the kernel picks (printed on stderr).
struct Dashboard {
  Dashboard(const std::string& dir, const std::string& qos_file, const std::vector<std::string>& extra = {})
      : log(dir + "/dashboard.log") {
    std::vector<std::string> argv = {kDashboard,
                                     "--dds",
                                     "cyclonedds",
                                     "--domain",
                                     std::to_string(domain_leader()),
                                     "--dds2",
                                     "fastdds",
                                     "--domain2",
                                     std::to_string(domain_follower()),
                                     "--port",
                                     "0",
                                     "--qos",
                                     qos_file};
    argv.insert(argv.end(), extra.begin(), extra.end());
    proc = std::make_unique<Proc>(argv, log);
    if (!wait_for_log(log, "serving on http://127.0.0.1:", 20s)) return;
    std::smatch m;
    const std::string text = teleop::test::slurp(log);
    if (std::regex_search(text, m, std::regex("serving on http://127\\.0\\.0\\.1:([0-9]+)/")))
      port = static_cast<std::uint16_t>(std::stoi(m[1]));
  }
  [[nodiscard]] bool wait_matched(const std::string& topic, const char* vendor, int domain) const {
    return wait_for_log(log, "matched " + topic + " (" + vendor + " domain " + std::to_string(domain) + ")", 20s);
  }
  std::string log;
  std::unique_ptr<Proc> proc;
  std::uint16_t port{0};
};

class TeleopDashboard : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = teleop::test::fresh_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    // Reliable states, so every sample reaches the dashboard and equality checks can pick any.
    qos_file = teleop::test::write_test_qos(dir, 256);
    qos = tp::load_qos_profile(qos_file);
    t_start = realtime_ns();
  }
  // Starts the dashboard and the feeder, once every stream matched.
  void start_session(std::uint64_t last = 0) {
    dash = std::make_unique<Dashboard>(dir, qos_file);
    ASSERT_NE(dash->port, 0) << teleop::test::slurp(dash->log);
    feeder = std::make_unique<Feeder>(qos);
    for (const char* topic : {tp::topics::kLeaderState, tp::topics::kFollowerState, tp::topics::kLeaderMonitor})
      ASSERT_TRUE(dash->wait_matched(topic, "cyclonedds", domain_leader())) << teleop::test::slurp(dash->log);
    for (const char* topic : {tp::topics::kLeaderState, tp::topics::kFollowerState})
      ASSERT_TRUE(dash->wait_matched(topic, "fastdds", domain_follower())) << teleop::test::slurp(dash->log);
    ASSERT_TRUE(feeder->wait_for_match());
    feeder->start(last);
  }
  void TearDown() override {
    if (feeder) feeder->stop();
    if (dash) {
      dash->proc->signal(SIGINT);
      EXPECT_EQ(dash->proc->wait_for(20s), 0) << teleop::test::slurp(dash->log);
    }
  }
  std::string dir, qos_file;
  tp::QosProfile qos;
  std::int64_t t_start{0};
  std::unique_ptr<Dashboard> dash;
  std::unique_ptr<Feeder> feeder;
};

std::string channel_topic(const char* vendor, int domain, const char* topic) {
  return std::string(vendor) + "/d" + std::to_string(domain) + "/" + topic;
}

std::uint32_t le32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(s[at + static_cast<std::size_t>(i)]);
  return v;
}

std::uint64_t le64(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(s[at + static_cast<std::size_t>(i)]);
  return v;
}

std::span<const std::uint8_t> payload_of(const std::string& frame) {
  return {reinterpret_cast<const std::uint8_t*>(frame.data()) + 13, frame.size() - 13};
}

// The sample as published, without the wall-clock stamp (which the feeder takes at write time).
void expect_state_is_published(tp::TaskSpaceState got, tp::Role role, const std::string& what) {
  tp::TaskSpaceState want = make_state(role, got.seq);
  want.stamp_ns = got.stamp_ns;
  EXPECT_EQ(got, want) << what << " seq " << got.seq;
}

TEST_F(TeleopDashboard, ServesThePageItsScriptAndDebiansChartJs) {
  dash = std::make_unique<Dashboard>(dir, qos_file);
  ASSERT_NE(dash->port, 0) << teleop::test::slurp(dash->log);
  const auto page = teleop::test::http_get(dash->port, "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.content_type.find("text/html"), std::string::npos);
  for (const char* part :
       {"<canvas id=\"xy\"", "<canvas id=\"mode\"", "src=\"/js/chart.min.js\"", "src=\"/dashboard.js\""})
    EXPECT_NE(page.body.find(part), std::string::npos) << part;

  const auto script = teleop::test::http_get(dash->port, "/dashboard.js");
  EXPECT_EQ(script.status, 200);
  EXPECT_NE(script.body.find("\"/live\""), std::string::npos);

  const auto chart = teleop::test::http_get(dash->port, "/js/chart.min.js");
  ASSERT_EQ(chart.status, 200) << chart.body;
  EXPECT_NE(chart.content_type.find("javascript"), std::string::npos);
  EXPECT_EQ(chart.body, teleop::test::slurp(kChartJs)) << "not the file of Debian's libjs-chart.js";

  EXPECT_EQ(teleop::test::http_get(dash->port, "/js/../../etc/passwd").status, 404);
  EXPECT_EQ(teleop::test::http_get(dash->port, "/nothing-here").status, 404);
}

TEST_F(TeleopDashboard, FoxgloveClientGetsSchemasAndTheSamplesBytesAsReceived) {
  start_session();
  teleop::test::WsClient ws(dash->port, "/", "foxglove.websocket.v1");
  EXPECT_EQ(ws.chosen_subprotocol(), "foxglove.websocket.v1");

  const auto info_msg = ws.read();
  ASSERT_FALSE(info_msg.binary);
  const json info = json::parse(info_msg.data);
  EXPECT_EQ(info.at("op"), "serverInfo");
  EXPECT_EQ(info.at("name"), "teleop_dashboard");
  EXPECT_TRUE(info.at("capabilities").is_array());

  const auto adv_msg = ws.read();
  ASSERT_FALSE(adv_msg.binary);
  const json adv = json::parse(adv_msg.data);
  ASSERT_EQ(adv.at("op"), "advertise");
  std::map<std::string, json> by_topic;
  for (const auto& ch : adv.at("channels")) by_topic[ch.at("topic")] = ch;
  EXPECT_EQ(by_topic.size(), 2u * 13u) << "every teleop topic of both sources";
  const std::string leader_topic = channel_topic("cyclonedds", domain_leader(), tp::topics::kLeaderState);
  const std::string monitor_topic = channel_topic("cyclonedds", domain_leader(), tp::topics::kLeaderMonitor);
  const std::string follower_topic = channel_topic("fastdds", domain_follower(), tp::topics::kFollowerState);
  for (const auto& [topic, type] : {std::pair{leader_topic, "teleop::msg::dds_::TaskSpaceState_"},
                                    std::pair{monitor_topic, "teleop::msg::dds_::MonitorReport_"},
                                    std::pair{follower_topic, "teleop::msg::dds_::TaskSpaceState_"}}) {
    ASSERT_TRUE(by_topic.contains(topic)) << topic;
    const json& ch = by_topic[topic];
    EXPECT_EQ(ch.at("encoding"), "cdr");
    EXPECT_EQ(ch.at("schemaEncoding"), "omgidl");
    EXPECT_EQ(ch.at("schemaName"), type);
    const std::string idl = ch.at("schema");
    EXPECT_NE(idl.find("module dds_"), std::string::npos);
    EXPECT_NE(idl.find("struct TaskSpaceState_"), std::string::npos);
    EXPECT_NE(idl.find("struct MonitorReport_"), std::string::npos);
  }
  const auto leader_ch = by_topic[leader_topic].at("id").get<std::uint32_t>();
  const auto monitor_ch = by_topic[monitor_topic].at("id").get<std::uint32_t>();
  const auto follower_ch = by_topic[follower_topic].at("id").get<std::uint32_t>();

  ws.send_text(json{{"op", "subscribe"},
                    {"subscriptions", {{{"id", 7}, {"channelId", leader_ch}}, {{"id", 9}, {"channelId", monitor_ch}}}}}
                   .dump());
  int states = 0, monitors = 0;
  std::uint64_t last_seq = 0;
  while (states < 50 || monitors < 2) {
    const auto m = ws.read();
    ASSERT_TRUE(m.binary) << m.data;
    ASSERT_GE(m.data.size(), 13u);
    ASSERT_EQ(static_cast<std::uint8_t>(m.data[0]), 0x01) << "Message Data opcode";
    const std::uint32_t sub = le32(m.data, 1);
    const std::uint64_t log_ns = le64(m.data, 5);
    EXPECT_GE(log_ns, static_cast<std::uint64_t>(t_start));
    if (sub == 7) {
      tp::TaskSpaceState s;
      ASSERT_TRUE(tp::decode_cdr(payload_of(m.data), s)) << "payload is not the state's CDR";
      expect_state_is_published(s, tp::Role::leader, "leader state");
      EXPECT_GT(s.seq, last_seq) << "in order, none twice";
      last_seq = s.seq;
      ++states;
    } else {
      ASSERT_EQ(sub, 9u);
      tp::MonitorReport r;
      ASSERT_TRUE(tp::decode_cdr(payload_of(m.data), r)) << "payload is not the monitor report's CDR";
      tp::MonitorReport want = make_monitor(r.seq);
      want.stamp_ns = r.stamp_ns;
      EXPECT_EQ(r, want);
      ++monitors;
    }
  }

  // Unsubscribing 7 and subscribing 11 in that order: once an 11 frame arrives, no 7 follows.
  ws.send_text(json{{"op", "unsubscribe"}, {"subscriptionIds", {7, 9}}}.dump());
  ws.send_text(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 11}, {"channelId", follower_ch}}}}}.dump());
  int after = -1;
  while (after < 30) {
    const auto m = ws.read();
    ASSERT_TRUE(m.binary);
    const std::uint32_t sub = le32(m.data, 1);
    if (after >= 0) {
      EXPECT_EQ(sub, 11u) << "a frame of an unsubscribed subscription";
    }
    if (sub == 11) {
      tp::TaskSpaceState s;
      ASSERT_TRUE(tp::decode_cdr(payload_of(m.data), s));
      expect_state_is_published(s, tp::Role::follower, "follower state");
      ++after;
    }
  }

  // A subscription to a channel that does not exist is refused with a status message.
  ws.send_text(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 12}, {"channelId", 9999}}}}}.dump());
  for (;;) {
    const auto m = ws.read();
    if (m.binary) continue;
    const json st = json::parse(m.data);
    EXPECT_EQ(st.at("op"), "status");
    EXPECT_EQ(st.at("level"), 1);
    EXPECT_NE(st.at("message").get<std::string>().find("9999"), std::string::npos);
    break;
  }
}

// The frame's values are those of published samples: tips, references, errors, monitor, links.
void expect_frame_matches_published(const json& f) {
  const auto seq_l = f.at("seq_l").get<std::uint64_t>();
  const auto seq_f = f.at("seq_f").get<std::uint64_t>();
  const auto xl = f.at("xl").get<std::vector<double>>();
  const auto xf = f.at("xf").get<std::vector<double>>();
  const auto want_l = make_state(tp::Role::leader, seq_l).x;
  const auto want_f = make_state(tp::Role::follower, seq_f).x;
  ASSERT_EQ(xl.size(), 3u);
  ASSERT_EQ(xf.size(), 3u);
  double d2 = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(xl[k], want_l[k]) << "leader tip, seq " << seq_l;
    EXPECT_EQ(xf[k], want_f[k]) << "follower tip, seq " << seq_f;
    d2 += (xl[k] - xf[k]) * (xl[k] - xf[k]);
  }
  EXPECT_NEAR(f.at("sync_error").get<double>(), std::sqrt(d2), 1e-12);
  // The references are the peer's state as it reached each domain: a published sample too.
  const auto rf = f.at("rf").get<std::vector<double>>();
  ASSERT_EQ(rf.size(), 3u);
  EXPECT_EQ(rf[0], 0.25) << "the follower's reference is a leader state";
  const auto rl = f.at("rl").get<std::vector<double>>();
  ASSERT_EQ(rl.size(), 3u);
  EXPECT_EQ(rl[0], -0.25) << "the leader's reference is a follower state";
  const json& mon = f.at("monitor_l");
  ASSERT_TRUE(mon.is_object());
  EXPECT_EQ(mon.at("mode"), 1);
  EXPECT_EQ(mon.at("v2"), 0.25);
  EXPECT_EQ(mon.at("radius"), 2.0);
  EXPECT_EQ(mon.at("violations"), 3);
  EXPECT_TRUE(f.at("monitor_f").is_null()) << "nothing published the follower's monitor";
  for (const char* l : {"link_lf", "link_fl"}) {
    ASSERT_TRUE(f.at(l).is_object()) << l;
    EXPECT_FALSE(f.at(l).at("delay_ms").is_null() && f.at(l).at("sent_total").is_null()) << l;
  }
  ASSERT_TRUE(f.at("loop_l").is_object());
  EXPECT_EQ(f.at("loop_l").at("period_ns"), 1'000'000);
}

TEST_F(TeleopDashboard, PageStreamsCarryTheDecimatedValues) {
  constexpr std::uint64_t kLast = 1000;
  start_session(kLast);
  // The JSON endpoint: poll until a frame has seen both tips, both references and the monitor,
  // then until one has seen the last sample of every stream.
  std::optional<json> full, final_frame;
  std::int64_t since = 0;
  while (!final_frame) {
    const auto r = teleop::test::http_get(dash->port, "/api/frames?since=" + std::to_string(since));
    ASSERT_EQ(r.status, 200);
    const json j = json::parse(r.body);
    ASSERT_EQ(j.at("op"), "frames");
    EXPECT_EQ(j.at("sources").size(), 2u);
    for (const auto& f : j.at("frames")) {
      EXPECT_GT(f.at("i").get<std::int64_t>(), since) << "only frames after `since`";
      since = std::max(since, f.at("i").get<std::int64_t>());
      if (f.at("xl").is_null() || f.at("xf").is_null() || f.at("rl").is_null() || f.at("rf").is_null() ||
          f.at("monitor_l").is_null())
        continue;
      if (!full) full = f;
      if (f.at("seq_l") == kLast && f.at("seq_f") == kLast && f.at("link_lf").at("seq") == kLast &&
          f.at("link_fl").at("seq") == kLast)
        final_frame = f;
    }
    if (!final_frame) std::this_thread::sleep_for(50ms);
  }
  expect_frame_matches_published(*full);
  expect_frame_matches_published(*final_frame);
  // Every stream is reliable and in order, so once the last samples are in the counts are exact:
  // the leader's 10 missed ticks are not losses, the relay's 10 drops are.
  const json& f = *final_frame;
  EXPECT_EQ(f.at("loop_l").at("missed_total"), 10) << f.dump();
  EXPECT_EQ(f.at("loop_f").at("missed_total"), 0) << f.dump();
  EXPECT_EQ(f.at("link_lf").at("lost_total"), 10) << f.dump();
  EXPECT_EQ(f.at("link_lf").at("sent_total"), kLast - 10) << "the missed ticks were never sent";
  EXPECT_EQ(f.at("link_fl").at("sent_total"), kLast) << f.dump();
  EXPECT_EQ(f.at("link_fl").at("lost_total"), 0) << f.dump();

  // The WebSocket the page uses: the history first, then new frames, each with rising indexes.
  teleop::test::WsClient ws(dash->port, "/live", "");
  std::int64_t last = 0;
  int frames = 0;
  for (int n = 0; n < 3; ++n) {
    const auto m = ws.read();
    ASSERT_FALSE(m.binary);
    const json j = json::parse(m.data);
    ASSERT_EQ(j.at("op"), "frames");
    EXPECT_GT(j.at("received")
                  .at(channel_topic("cyclonedds", domain_leader(), tp::topics::kLeaderState))
                  .get<std::uint64_t>(),
              0u);
    for (const auto& fr : j.at("frames")) {
      EXPECT_GT(fr.at("i").get<std::int64_t>(), last);
      last = fr.at("i").get<std::int64_t>();
      ++frames;
    }
  }
  EXPECT_GT(frames, 0);
  EXPECT_GE(last, since) << "the stream carries the frames the endpoint had";
}

#ifdef TELEOP_NODE_EXE
// The served script, run under node with stub charts on a real /live message, fills every chart
// that has data and the status and value table (rendering itself is Chart.js's).
TEST_F(TeleopDashboard, PageScriptDrawsTheLiveFrames) {
  start_session();
  std::int64_t since = 0;
  for (bool ready = false; !ready;) {
    const json j = json::parse(teleop::test::http_get(dash->port, "/api/frames?since=" + std::to_string(since)).body);
    for (const auto& f : j.at("frames")) {
      since = f.at("i").get<std::int64_t>();
      ready = ready || (!f.at("rf").is_null() && !f.at("rl").is_null() && !f.at("monitor_l").is_null() &&
                        !f.at("link_lf").at("loss").is_null() && !f.at("loop_l").at("jitter_us").is_null());
    }
    if (!ready) std::this_thread::sleep_for(50ms);
  }
  const std::string script = dir + "/dashboard.js", message = dir + "/live.json", log = dir + "/node.log";
  std::ofstream(script) << teleop::test::http_get(dash->port, "/dashboard.js").body;
  {
    teleop::test::WsClient ws(dash->port, "/live", "");
    std::ofstream(message) << ws.read().data;
  }
  Proc node({TELEOP_NODE_EXE, TELEOP_PAGE_CHECK_JS, script, message}, log);
  ASSERT_EQ(node.wait_for(30s), 0) << teleop::test::slurp(log);
  const json out = json::parse(teleop::test::slurp(log));
  EXPECT_EQ(out.at("url"), "ws://127.0.0.1/live");
  const json& c = out.at("charts");
  auto points = [&](const char* chart, int dataset) { return c.at(chart).at("points").at(dataset).get<int>(); };
  for (int d = 0; d < 4; ++d) {
    EXPECT_GT(points("xy", d), 0) << "x-y projection, dataset " << d;
    EXPECT_GT(points("xz", d), 0) << "x-z projection, dataset " << d;
  }
  for (int d = 0; d < 3; ++d) EXPECT_GT(points("sync", d), 0) << "sync/tracking error " << d;
  EXPECT_GT(points("storage", 0), 0);  // V_1 of the leader
  EXPECT_GT(points("storage", 1), 0);  // V_2 of the leader
  EXPECT_EQ(points("storage", 2), 0) << "no follower monitor was published";
  EXPECT_GT(points("bound", 0), 0);
  EXPECT_GT(points("bound", 2), 0);  // the bound radius
  EXPECT_GT(points("mode", 0), 0);
  EXPECT_GT(points("delay", 0), 0);
  EXPECT_GT(points("delay", 1), 0);
  EXPECT_GT(points("loss", 0), 0);
  EXPECT_GT(points("jitter", 0), 0);
  EXPECT_GT(points("jitter", 2), 0);  // missed ticks of the leader
  for (const auto& [id, chart] : c.items()) EXPECT_EQ(chart.at("updates"), 1) << id << ": one redraw per message";
  EXPECT_NE(out.at("status").get<std::string>().find("live"), std::string::npos) << out.at("status");
  EXPECT_NE(out.at("now").get<std::string>().find("<td>run</td>"), std::string::npos) << out.at("now");
}
#endif

TEST_F(TeleopDashboard, CommandLine) {
  {
    Proc p({kDashboard, "--help"}, dir + "/help.log");
    EXPECT_EQ(p.wait_for(20s), 0);
    const std::string help = teleop::test::slurp(dir + "/help.log");
    EXPECT_NE(help.find("Examples:"), std::string::npos);
    EXPECT_NE(help.find("--bind"), std::string::npos);
  }
  {
    Proc p({kDashboard, "--dds", "fastdds", "--dds", "cyclonedds", "--domain", "1"}, dir + "/pairing.log");
    EXPECT_EQ(p.wait_for(20s), 2);
  }
  {
    Proc p({kDashboard, "--bind", "not-an-address", "--port", "0"}, dir + "/bind.log");
    EXPECT_EQ(p.wait_for(20s), 1) << teleop::test::slurp(dir + "/bind.log");
  }
  // A port already taken is refused with the address named (exit 1).
  dash = std::make_unique<Dashboard>(dir, qos_file);
  ASSERT_NE(dash->port, 0);
  Proc p({kDashboard, "--domain", std::to_string(domain_leader()), "--port", std::to_string(dash->port)},
         dir + "/taken.log");
  EXPECT_EQ(p.wait_for(20s), 1);
  EXPECT_NE(teleop::test::slurp(dir + "/taken.log").find("cannot listen on 127.0.0.1:" + std::to_string(dash->port)),
            std::string::npos)
      << teleop::test::slurp(dir + "/taken.log");
}

}  // namespace
