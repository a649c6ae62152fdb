// teleop_dashboard --allow-input driving teleop_leader --input browser, as processes: a Beast
// WebSocket client plays the page (Foxglove clientPublish: advertise, then client message data
// at 50 Hz, pressed or not) through a scripted drag, a release, a silence and a re-engage with
// the page's target elsewhere; the leader's log.csv, summary and stderr show what it did. And the
// refusals: no flag, a second client, a wrong topic or payload, a non-loopback bind.
#include <gtest/gtest.h>

#include "../node/proc.hpp"
#include "../transport/support.hpp"
#include "beast_client.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/topics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

using namespace std::chrono_literals;
using teleop::test::Proc;
using teleop::test::slurp;
using teleop::test::WsClient;
using teleop::transport::testing::eventually;  // polls a predicate until it holds or the timeout
namespace tp = teleop::transport;

namespace {

const std::string kScenario = std::string(TELEOP_SOURCE_DIR) + "/sim/scenarios/spatial_rtsbt.yaml";
constexpr const char* kFoxglove = "foxglove.websocket.v1";
// Domains no other test uses (the dashboard cases take 10..39, the input cases 93).
constexpr int kSessionDomain = 94, kNoFlagDomain = 96, kClientsDomain = 97, kBindDomain = 99;

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(TELEOP_TEST_TMP) + "/input_" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

using tp::realtime_ns;

// A DDS reader of the command topic in the test process: what the dashboard writes.
struct CommandTap {
  tp::Participant part;
  tp::Reader<tp::OperatorCommand> reader;
  explicit CommandTap(int domain)
      : part(tp::ParticipantOptions{tp::Vendor::cyclonedds, domain, std::nullopt, "test_command_tap", {}}),
        reader(part.make_reader<tp::OperatorCommand>(tp::topics::kOperatorCommand,
                                                     tp::default_qos_profile().at(tp::kQosCommand))) {}
};

// The dashboard on a port the kernel picks; port 0 until it says where it serves.
struct DashboardProc {
  std::string log;
  std::optional<Proc> proc;
  std::uint16_t port{0};
  DashboardProc(const std::string& dir, int domain, std::vector<std::string> extra) : log(dir + "/dashboard.log") {
    std::vector<std::string> argv = {
        TELEOP_DASHBOARD_EXE, "--dds", "cyclonedds", "--domain", std::to_string(domain), "--port", "0",
        "--duration",         "60"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    proc.emplace(argv, log);
    const std::regex serving("serving on http://127\\.0\\.0\\.1:([0-9]+)/");
    std::smatch m;
    std::string text;
    if (eventually([&] { return std::regex_search(text = slurp(log), m, serving); }, 20s))
      port = static_cast<std::uint16_t>(std::stoi(m[1]));
  }
};

nlohmann::json read_json(WsClient& ws) {
  const auto m = ws.read();
  EXPECT_FALSE(m.binary);
  return nlohmann::json::parse(m.data);
}

std::string advertise(const std::string& topic, const std::string& encoding = "json") {
  return nlohmann::json{
      {"op", "advertise"},
      {"channels",
       {{{"id", 1}, {"topic", topic}, {"encoding", encoding}, {"schemaName", "teleop::msg::dds_::OperatorCommand_"}}}}}
      .dump();
}

// Client message data: opcode 0x01, uint32 channel id (little endian), the JSON payload.
std::string command_frame(const std::array<double, 3>& target, bool engaged, std::uint32_t channel = 1) {
  std::string f(5, '\0');
  f[0] = 0x01;
  for (int i = 0; i < 4; ++i) f[1 + i] = static_cast<char>((channel >> (8 * i)) & 0xffu);
  return f + nlohmann::json{{"target", target}, {"engaged", engaged}}.dump();
}

// Sends the page's command every 20 ms for `span`; target(s) with s the seconds since the start.
void play(WsClient& ws, std::chrono::milliseconds span, bool engaged,
          const std::function<std::array<double, 3>(double)>& target) {
  const auto t0 = std::chrono::steady_clock::now();
  for (auto next = t0; next - t0 < span; next += 20ms) {
    std::this_thread::sleep_until(next);
    ws.send_binary(command_frame(target(std::chrono::duration<double>(next - t0).count()), engaged));
  }
}

// The leader's tip at session time t (the row of log.csv nearest to it).
struct TipLog {
  std::vector<double> t;
  std::vector<std::array<double, 3>> X;
  explicit TipLog(const std::string& csv) {
    std::istringstream in(csv);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> names;
    std::istringstream hs(line);
    for (std::string h; std::getline(hs, h, ',');) names.push_back(h);
    auto index = [&](const std::string& n) {
      return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
    };
    const int it = index("t"), ix = index("r_X_x"), iy = index("r_X_y"), iz = index("r_X_z");
    const int last = std::max({it, ix, iy, iz});
    if (last >= static_cast<int>(names.size())) return;  // a column is missing: no rows, the test says so
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      std::istringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
      if (static_cast<int>(cells.size()) <= last) continue;
      auto num = [&](int i) { return std::stod(cells[static_cast<std::size_t>(i)]); };
      t.push_back(num(it));
      X.push_back({num(ix), num(iy), num(iz)});
    }
  }
  [[nodiscard]] std::array<double, 3> at(double ts) const {
    std::size_t best = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (std::abs(t[i] - ts) < std::abs(t[best] - ts)) best = i;
    return X[best];
  }
};

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

}  // namespace

// The whole path: page -> dashboard (clientPublish) -> DDS -> leader's browser reader -> slot ->
// shaper -> operator spring -> the simulated leader arm. Phases are stamped on CLOCK_REALTIME and
// mapped onto the leader's session time with its summary's epoch.
TEST(TeleopDashboardInput, PageDragMovesTheLeaderReleaseHoldsSilenceHoldsAndReEngageDoesNotJump) {
  const std::string dir = fresh_dir("session");
  const std::string d = std::to_string(kSessionDomain);
  Proc follower({TELEOP_FOLLOWER_EXE, "--config", kScenario, "--dds", "cyclonedds", "--domain", d, "--duration", "12",
                 "--log", dir + "/follower", "--no-plots", "-q"},
                dir + "/f.log");
  Proc leader({TELEOP_LEADER_EXE, "--config", kScenario, "--dds", "cyclonedds", "--domain", d, "--duration", "12",
               "--log", dir + "/leader", "--no-plots", "--input", "browser"},
              dir + "/l.log");
  DashboardProc dash(dir, kSessionDomain, {"--allow-input"});
  ASSERT_NE(dash.port, 0) << slurp(dash.log);
  WsClient ws(dash.port, "/", kFoxglove);
  const auto info = read_json(ws);
  ASSERT_EQ(info.at("op"), "serverInfo");
  EXPECT_EQ(info.at("capabilities"), nlohmann::json::array({"clientPublish"}));
  EXPECT_EQ(info.at("supportedEncodings"), nlohmann::json::array({"json"}));
  ASSERT_EQ(read_json(ws).at("op"), "advertise");
  ws.send_text(advertise(tp::topics::kOperatorCommand));

  // Released heartbeats until the session runs (log.csv gets rows, flushed once a second).
  const std::array<double, 3> base{3.0, 0.0, 0.0};  // the page's own coordinates: only displacements count
  const auto fixed = [](std::array<double, 3> p) { return [p](double) { return p; }; };
  ASSERT_TRUE(eventually(
      [&] {
        play(ws, 100ms, false, fixed(base));
        std::ifstream f(dir + "/leader/log.csv");
        std::string line;
        int lines = 0;
        while (lines < 3 && std::getline(f, line)) ++lines;
        return lines >= 3;
      },
      40s))
      << slurp(dir + "/l.log");
  play(ws, 500ms, false, fixed(base));
  const std::int64_t t_engage = realtime_ns();
  // Drag +0.1 m along x over 1 s (0.1 m/s, under rate_max), then hold still while engaged.
  play(ws, 1000ms, true, [&](double s) { return std::array<double, 3>{base[0] + 0.1 * std::min(s, 1.0), 0.0, 0.0}; });
  const std::array<double, 3> dragged{base[0] + 0.1, 0.0, 0.0};
  play(ws, 500ms, true, fixed(dragged));
  const std::int64_t t_release = realtime_ns();
  play(ws, 1000ms, false, fixed(dragged));
  const std::int64_t t_silence = realtime_ns();
  std::this_thread::sleep_for(1000ms);  // the page went away: nothing for 1 s
  const std::int64_t t_back = realtime_ns();
  // Back with the page's target somewhere else entirely: released first (the leader needs to
  // see a release after a loss), then engaged and a drag of +0.05 m along y.
  const std::array<double, 3> elsewhere{7.0, -2.0, 1.0};
  play(ws, 300ms, false, fixed(elsewhere));
  const std::int64_t t_reengage = realtime_ns();
  play(ws, 500ms, true, [&](double s) {
    return std::array<double, 3>{elsewhere[0], elsewhere[1] + 0.05 * std::min(s / 0.5, 1.0), elsewhere[2]};
  });
  play(ws, 500ms, true, fixed({elsewhere[0], elsewhere[1] + 0.05, elsewhere[2]}));
  const std::int64_t t_end = realtime_ns();
  play(ws, 300ms, false, fixed({elsewhere[0], elsewhere[1] + 0.05, elsewhere[2]}));

  ASSERT_EQ(leader.wait_for(60s), 0) << slurp(dir + "/l.log");
  ASSERT_EQ(follower.wait_for(30s), 0) << slurp(dir + "/f.log");
  const auto summary = nlohmann::json::parse(slurp(dir + "/leader/summary.json"));
  const auto E = summary.at("node").at("session").at("epoch_realtime_ns").get<std::int64_t>();
  const TipLog tip(slurp(dir + "/leader/log.csv"));
  ASSERT_GT(tip.t.size(), 100u);
  auto X = [&](std::int64_t rt) { return tip.at(1e-9 * static_cast<double>(rt - E)); };

  const auto x0 = X(t_engage), x1 = X(t_release), x2 = X(t_silence), x3 = X(t_back), x4 = X(t_reengage), x5 = X(t_end);
  // Engaged: the tip follows the drag (the spring's give and the coupling to the follower allow 2 cm).
  EXPECT_NEAR(x1[0] - x0[0], 0.1, 0.02);
  EXPECT_NEAR(x1[1] - x0[1], 0.0, 0.01);
  // Released: held where it was; silent: held (damped) too.
  EXPECT_LT(distance(x2, x1), 0.01);
  EXPECT_LT(distance(x3, x2), 0.01);
  EXPECT_LT(distance(x4, x3), 0.01);
  // Re-engaged with the page's target 4 m away: no jump, only the drag's +0.05 m along y.
  EXPECT_NEAR(x5[1] - x4[1], 0.05, 0.015);
  EXPECT_NEAR(x5[0] - x4[0], 0.0, 0.01);
  // No jump anywhere: the tip's speed between two rows (10 ms apart, more across a missed
  // deadline) stays near the target's rate limit, 0.25 m/s; a jump onto the page's 4 m would not.
  double speed_max = 0.0;
  for (std::size_t i = 1; i < tip.X.size(); ++i)
    if (tip.t[i] > tip.t[i - 1])
      speed_max = std::max(speed_max, distance(tip.X[i], tip.X[i - 1]) / (tip.t[i] - tip.t[i - 1]));
  EXPECT_LT(speed_max, 0.5) << "m/s: a jump of the tip";

  const auto& in = summary.at("input");
  EXPECT_EQ(in.at("device"), "browser");
  EXPECT_EQ(in.at("connects").get<int>(), 1);     // one page, one connection
  EXPECT_EQ(in.at("engagements").get<int>(), 2);  // the drag and the re-engage
  EXPECT_GE(in.at("losses").get<int>(), 1);       // the silence
  const std::string llog = slurp(dir + "/l.log");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(llog, m,
                                std::regex("input browser: ([0-9]+) commands accepted; rejected: 0 stale, 0 "
                                           "non_finite, 0 bad_dimension, 0 out_of_range, 0 old_seq, 0 duplicate_seq")))
      << llog;
  EXPECT_GT(std::stoi(m[1]), 200);
  EXPECT_NE(slurp(dash.log).find("client 1 has control of the leader"), std::string::npos) << slurp(dash.log);
}

// Without --allow-input the dashboard only listens: no clientPublish capability, advertise and
// binary frames answered with a status naming the flag, and no writer of the command topic.
TEST(TeleopDashboardInput, WithoutTheFlagClientPublishIsRefusedAndNothingReachesDds) {
  const std::string dir = fresh_dir("noflag");
  CommandTap tap(kNoFlagDomain);
  auto& reader = tap.reader;
  DashboardProc dash(dir, kNoFlagDomain, {});
  ASSERT_NE(dash.port, 0) << slurp(dash.log);
  WsClient ws(dash.port, "/", kFoxglove);
  const auto info = read_json(ws);
  EXPECT_TRUE(info.at("capabilities").empty()) << info.dump();
  EXPECT_FALSE(info.contains("supportedEncodings"));
  ASSERT_EQ(read_json(ws).at("op"), "advertise");
  ws.send_text(advertise(tp::topics::kOperatorCommand));
  auto st = read_json(ws);
  EXPECT_EQ(st.at("op"), "status");
  EXPECT_EQ(st.at("level"), 2);
  EXPECT_NE(st.at("message").get<std::string>().find("--allow-input"), std::string::npos) << st.dump();
  for (int i = 0; i < 10; ++i) ws.send_binary(command_frame({0.1, 0.2, 0.3}, true));
  st = read_json(ws);
  EXPECT_NE(st.at("message").get<std::string>().find("--allow-input"), std::string::npos) << st.dump();
  // The /live page is not offered control either: its first message is the frames.
  WsClient live(dash.port, "/live", "");
  EXPECT_EQ(read_json(live).at("op"), "frames");
  std::this_thread::sleep_for(500ms);  // discovery on one host takes well under this
  EXPECT_EQ(reader.matched(), 0);
  tp::OperatorCommand c;
  EXPECT_FALSE(reader.try_take(c));
}

// With --allow-input: one client at a time, only the command topic as json, well-formed payloads;
// what is taken reaches DDS stamped and numbered by the dashboard, under the client's id.
TEST(TeleopDashboardInput, OneClientAtATimeOnlyTheCommandTopicAndWhatIsTakenReachesDds) {
  const std::string dir = fresh_dir("clients");
  CommandTap tap(kClientsDomain);
  auto& reader = tap.reader;
  DashboardProc dash(dir, kClientsDomain, {"--allow-input"});
  ASSERT_NE(dash.port, 0) << slurp(dash.log);
  ASSERT_TRUE(reader.wait_for_match(20s)) << slurp(dash.log);

  WsClient live(dash.port, "/live", "");
  const auto offer = read_json(live);  // the page is offered control first
  EXPECT_EQ(offer.at("op"), "input");
  EXPECT_EQ(offer.at("topic"), tp::topics::kOperatorCommand);

  WsClient a(dash.port, "/", kFoxglove), b(dash.port, "/", kFoxglove);
  for (WsClient* c : {&a, &b}) {
    ASSERT_EQ(read_json(*c).at("op"), "serverInfo");
    ASSERT_EQ(read_json(*c).at("op"), "advertise");
  }
  b.send_text(advertise("rt/teleop/leader/state"));
  auto st = read_json(b);
  EXPECT_NE(st.at("message").get<std::string>().find("only rt/teleop/operator/command as json"), std::string::npos)
      << st.dump();
  b.send_text(advertise(tp::topics::kOperatorCommand, "cdr"));
  EXPECT_EQ(read_json(b).at("op"), "status");
  a.send_text(advertise(tp::topics::kOperatorCommand));
  b.send_text(advertise(tp::topics::kOperatorCommand));
  st = read_json(b);
  EXPECT_NE(st.at("message").get<std::string>().find("another client has control"), std::string::npos) << st.dump();
  b.send_binary(command_frame({9.0, 9.0, 9.0}, true));  // not taken: b does not hold control
  EXPECT_EQ(read_json(b).at("op"), "status");

  const std::int64_t t0 = realtime_ns();
  a.send_binary(command_frame({0.1, 0.2, 0.3}, true));
  a.send_binary(command_frame({0.4, 0.5, 0.6}, false));
  std::string bad = command_frame({0.0, 0.0, 0.0}, true);
  a.send_binary(bad.substr(0, 5) + R"({"target":[1,2,3,4],"engaged":true})");
  EXPECT_NE(read_json(a).at("message").get<std::string>().find("2 or 3 numbers"), std::string::npos);
  a.send_binary(bad.substr(0, 5) + R"({"target":[1,2,3],"engaged":1})");
  EXPECT_NE(read_json(a).at("message").get<std::string>().find("engaged"), std::string::npos);
  a.send_binary(command_frame({0.0, 0.0, 0.0}, true, 7));
  EXPECT_NE(read_json(a).at("message").get<std::string>().find("not advertised"), std::string::npos);

  std::vector<tp::OperatorCommand> got;
  ASSERT_TRUE(eventually(
      [&] {
        tp::OperatorCommand c;
        while (reader.try_take(c)) got.push_back(c);
        return got.size() >= 2;
      },
      10s));
  std::this_thread::sleep_for(200ms);
  tp::OperatorCommand extra;
  while (reader.try_take(extra)) got.push_back(extra);
  ASSERT_EQ(got.size(), 2u) << "only a's two well-formed commands";
  EXPECT_EQ(got[0].target, (std::array<double, 3>{0.1, 0.2, 0.3}));
  EXPECT_EQ(got[0].engaged, 1);
  EXPECT_EQ(got[1].target, (std::array<double, 3>{0.4, 0.5, 0.6}));
  EXPECT_EQ(got[1].engaged, 0);
  EXPECT_EQ(got[0].dim, 3);
  EXPECT_EQ(got[1].seq, got[0].seq + 1);
  EXPECT_EQ(got[0].source_id, got[1].source_id);
  EXPECT_GE(got[0].stamp_ns, t0);
  EXPECT_LE(got[1].stamp_ns, realtime_ns());

  // a lets go (unadvertise): b may take control now.
  a.send_text(R"({"op":"unadvertise","channelIds":[1]})");
  ASSERT_TRUE(eventually([&] { return slurp(dash.log).find("released control") != std::string::npos; }, 10s));
  b.send_text(advertise(tp::topics::kOperatorCommand));
  b.send_binary(command_frame({0.7, 0.8, 0.9}, false));
  tp::OperatorCommand c;
  ASSERT_TRUE(eventually([&] { return reader.try_take(c); }, 10s));
  EXPECT_EQ(c.target, (std::array<double, 3>{0.7, 0.8, 0.9}));
  EXPECT_NE(c.source_id, got[0].source_id);
}

// Moving a robot from a page without a login: only on a loopback address unless said twice.
TEST(TeleopDashboardInput, NonLoopbackBindWithTheFlagIsRefusedUnlessOverridden) {
  const std::string dir = fresh_dir("bind");
  {
    Proc p({TELEOP_DASHBOARD_EXE, "--bind", "0.0.0.0", "--allow-input", "--port", "0"}, dir + "/any.log");
    EXPECT_EQ(p.wait_for(20s), 2);
    EXPECT_NE(slurp(dir + "/any.log").find("--allow-input on --bind 0.0.0.0 refused"), std::string::npos)
        << slurp(dir + "/any.log");
  }
  {
    Proc p({TELEOP_DASHBOARD_EXE, "--allow-remote-input", "--port", "0"}, dir + "/remote_only.log");
    EXPECT_EQ(p.wait_for(20s), 2) << "--allow-remote-input needs --allow-input";
  }
  {
    Proc p({TELEOP_DASHBOARD_EXE, "--dds", "cyclonedds", "--domain", std::to_string(kBindDomain), "--bind", "0.0.0.0",
            "--allow-input", "--allow-remote-input", "--port", "0", "--duration", "0.5"},
           dir + "/override.log");
    EXPECT_EQ(p.wait_for(30s), 0) << slurp(dir + "/override.log");
    EXPECT_NE(slurp(dir + "/override.log").find("input allowed"), std::string::npos);
  }
  {
    Proc p({TELEOP_DASHBOARD_EXE, "--dds", "cyclonedds", "--domain", std::to_string(kBindDomain), "--bind", "127.0.0.2",
            "--allow-input", "--port", "0", "--duration", "0.5"},
           dir + "/loopback.log");
    EXPECT_EQ(p.wait_for(30s), 0) << "127.0.0.0/8 is loopback: " << slurp(dir + "/loopback.log");
  }
}

// The served page scripts under node with a stub DOM (page_input_check.js, when Debian's nodejs
// is installed): offered input, "take control" advertises the command channel, heartbeats say
// released, a press in the x-y projection engages at the pointer, a drag moves the target by the
// pointer's displacement, release says released, giving control back unadvertises and stops.
TEST(TeleopDashboardInput, PageScriptTakesControlAndSendsItsDragAsClientPublish) {
#ifndef TELEOP_NODE_EXE
  GTEST_SKIP() << "node (Debian nodejs) is not installed";
#else
  const std::string dir = fresh_dir("page");
  DashboardProc dash(dir, kNoFlagDomain, {});
  ASSERT_NE(dash.port, 0) << slurp(dash.log);
  const auto input_js = teleop::test::http_get(dash.port, "/input.js");
  ASSERT_EQ(input_js.status, 200);
  EXPECT_NE(teleop::test::http_get(dash.port, "/").body.find("src=\"/input.js\""), std::string::npos);
  std::ofstream(dir + "/dashboard.js") << teleop::test::http_get(dash.port, "/dashboard.js").body;
  std::ofstream(dir + "/input.js") << input_js.body;
  Proc node({TELEOP_NODE_EXE, TELEOP_PAGE_INPUT_CHECK_JS, dir + "/dashboard.js", dir + "/input.js"}, dir + "/node.log");
  ASSERT_EQ(node.wait_for(30s), 0) << slurp(dir + "/node.log");
  const auto out = nlohmann::json::parse(slurp(dir + "/node.log"));
  EXPECT_EQ(out.at("protocol"), kFoxglove);
  EXPECT_EQ(out.at("shown"), "") << "the control panel is shown";
  EXPECT_TRUE(out.at("timerStopped").get<bool>());
  const auto& sent = out.at("sent");
  ASSERT_GE(sent.size(), 4u) << out.dump();
  const auto& adv = sent.front().at("text");
  EXPECT_EQ(adv.at("op"), "advertise");
  EXPECT_EQ(adv.at("channels").at(0).at("topic"), tp::topics::kOperatorCommand);
  EXPECT_EQ(adv.at("channels").at(0).at("encoding"), "json");
  EXPECT_EQ(sent.back().at("text").at("op"), "unadvertise");
  std::vector<nlohmann::json> commands;
  for (std::size_t i = 1; i + 1 < sent.size(); ++i) {
    EXPECT_EQ(sent[i].at("opcode"), 1);
    EXPECT_EQ(sent[i].at("channel"), 1);
    commands.push_back(sent[i].at("payload"));
  }
  ASSERT_GE(commands.size(), 5u);
  // Released at the leader's tip, engaged at the press, the drag's +50 mm along x, released.
  EXPECT_EQ(commands[0], (nlohmann::json{{"target", {0.1, 0.2, 0.3}}, {"engaged", false}}));
  EXPECT_EQ(commands[1].at("engaged"), true);
  EXPECT_NEAR(commands[2].at("target").at(0).get<double>() - commands[1].at("target").at(0).get<double>(), 0.05, 1e-12);
  EXPECT_EQ(commands[2].at("engaged"), true);
  EXPECT_EQ(commands.back().at("engaged"), false);
  EXPECT_EQ(commands.back().at("target"), commands[2].at("target")) << "released where the drag ended";
#endif
}
