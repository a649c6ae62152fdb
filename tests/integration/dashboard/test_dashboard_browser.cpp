// The live page in a real browser: Debian's chromium, headless, driven over the DevTools protocol
// (its own WebSocket, spoken with the tests' Boost.Beast client). The dashboard runs against
// in-process publishers of a session whose values move; the test waits until the page says it
// is live, reads the values its table shows, reads them again a second later (they must have
// changed with the session), checks that every chart drew points, and keeps a screenshot. And the
// page as the leader's input (--allow-input): the browser's own mouse events drag the target in the
// x-y projection, and the commands that reach DDS follow the pointer, keep their heartbeat while
// the button is held still, and say released when it is let go.
#include <gtest/gtest.h>

#include "../node/proc.hpp"
#include "../record/record_support.hpp"
#include "beast_client.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/topics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <regex>
#include <thread>
#include <vector>

namespace {

using namespace std::chrono_literals;
namespace tp = teleop::transport;
using nlohmann::json;
using teleop::test::Proc;

constexpr int kDomain = 47;       // this file's own (the other dashboard tests use 10..39 and 94..99)
constexpr int kInputDomain = 48;  // the drag case's
constexpr std::uint32_t kSession = 9;

// A moving session: both states on a circle, the leader's monitor, at 200 Hz.
class MovingSession {
 public:
  MovingSession(const tp::QosProfile& qos, int domain)
      : part_(options(domain)),
        ls_(part_.make_writer<tp::TaskSpaceState>(tp::topics::kLeaderState, qos.at(tp::kQosState))),
        fs_(part_.make_writer<tp::TaskSpaceState>(tp::topics::kFollowerState, qos.at(tp::kQosState))),
        lm_(part_.make_writer<tp::MonitorReport>(tp::topics::kLeaderMonitor, qos.at(tp::kQosMonitor))) {}
  ~MovingSession() { stop(); }
  void start() {
    thread_ = std::thread([this] {
      for (std::uint64_t k = 1; !stop_.load(); ++k) {
        const double t = 0.005 * static_cast<double>(k);
        (void)ls_.write(state(tp::Role::leader, k, t));
        (void)fs_.write(state(tp::Role::follower, k, t - 0.05));
        if (k % 20 == 0) (void)lm_.write(monitor(k / 20, t));
        std::this_thread::sleep_for(5ms);
      }
    });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  static tp::ParticipantOptions options(int domain) {
    tp::ParticipantOptions o;
    o.vendor = tp::Vendor::cyclonedds;
    o.domain_id = domain;
    return o;
  }
  static tp::TaskSpaceState state(tp::Role role, std::uint64_t seq, double t) {
    tp::TaskSpaceState s;
    s.role = role;
    s.session_id = kSession;
    s.seq = seq;
    s.stamp_ns = teleop::test::realtime_ns();
    s.period_ns = 5'000'000;
    s.dim = 3;
    s.x = {0.3 * std::cos(t), 0.3 * std::sin(t), -1.0};
    s.xdot = {-0.3 * std::sin(t), 0.3 * std::cos(t), 0.0};
    for (std::size_t i = 0; i < s.storage.size(); ++i) s.storage[i] = 0.125 * static_cast<double>(i);
    s.storage_count = 8;
    return s;
  }
  static tp::MonitorReport monitor(std::uint64_t seq, double t) {
    tp::MonitorReport m;
    m.role = tp::Role::leader;
    m.session_id = kSession;
    m.seq = seq;
    m.stamp_ns = teleop::test::realtime_ns();
    m.mode = 1;  // run
    m.storage = {0.5 + 0.1 * std::sin(t), 0.25, 0.1, 0.05, 2.0, 0.0, 3.0, 0.5};
    m.storage_count = 8;
    return m;
  }
  tp::Participant part_;
  tp::Writer<tp::TaskSpaceState> ls_, fs_;
  tp::Writer<tp::MonitorReport> lm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string base64_decode(const std::string& in) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::string out;
  int bits = 0, acc = 0;
  for (char c : in) {
    const int v = value(c);
    if (v < 0) continue;  // '=' padding
    acc = (acc << 6) | v;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

// One page of the browser, over the DevTools protocol: a command and its result.
class DevToolsPage {
 public:
  DevToolsPage(std::uint16_t port, const std::string& target) : ws_(port, target, "") {}
  json call(const std::string& method, const json& params = json::object()) {
    const int id = ++id_;
    ws_.send_text(json{{"id", id}, {"method", method}, {"params", params}}.dump());
    for (;;) {  // events in between are skipped
      const json m = json::parse(ws_.read().data);
      if (m.value("id", 0) == id) return m;
    }
  }
  // The value of a JavaScript expression in the page (a string or a number or JSON text).
  json eval(const std::string& expression) {
    const json r = call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}});
    return r.at("result").at("result").value("value", json());
  }

 private:
  teleop::test::WsClient ws_;
  int id_{0};
};

// The dashboard (with `extra` options) on a port the kernel picks, fed by a moving session, and
// headless chromium showing its page, driven over DevTools; ready once the page says it is live.
struct LivePage {
  LivePage(const std::string& name, int domain, const std::vector<std::string>& extra)
      : dir(teleop::test::fresh_dir(name)),
        qos_file(teleop::test::write_test_qos(dir, 64)),
        qos(tp::load_qos_profile(qos_file)) {
    open(domain, extra);  // gtest's ASSERTs return: not from a constructor
  }
  void open(int domain, const std::vector<std::string>& extra) {
    std::vector<std::string> argv = {TELEOP_DASHBOARD_EXE,
                                     "--dds",
                                     "cyclonedds",
                                     "--domain",
                                     std::to_string(domain),
                                     "--port",
                                     "0",
                                     "--qos",
                                     qos_file};
    argv.insert(argv.end(), extra.begin(), extra.end());
    dash.emplace(argv, dir + "/dashboard.log");
    const std::string log = dir + "/dashboard.log";
    ASSERT_TRUE(teleop::test::wait_for_log(log, "serving on http://127.0.0.1:", 20s)) << teleop::test::slurp(log);
    std::smatch m;
    const std::string dlog = teleop::test::slurp(log);
    ASSERT_TRUE(std::regex_search(dlog, m, std::regex("serving on (http://127\\.0\\.0\\.1:[0-9]+/)")));
    const std::string url = m[1];
    session.emplace(qos, domain);
    ASSERT_TRUE(teleop::test::wait_for_log(log, "matched rt/teleop/leader/monitor", 20s));
    ASSERT_TRUE(teleop::test::wait_for_log(log, "matched rt/teleop/follower/state", 20s));
    session->start();

    // Headless, as root (no sandbox), port 0: chromium prints the DevTools address it took.
    browser.emplace(
        std::vector<std::string>{TELEOP_CHROMIUM_EXE, "--headless=new", "--no-sandbox", "--disable-gpu",
                                 "--hide-scrollbars", "--window-size=1400,1700", "--user-data-dir=" + dir + "/profile",
                                 // a page without focus must keep its 30 ms command timer (the drag case)
                                 "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
                                 "--disable-backgrounding-occluded-windows", "--remote-debugging-port=0",
                                 "--remote-allow-origins=*", "about:blank"},
        dir + "/chromium.log");
    ASSERT_TRUE(teleop::test::wait_for_log(dir + "/chromium.log", "DevTools listening on ws://127.0.0.1:", 60s))
        << teleop::test::slurp(dir + "/chromium.log");
    const std::string clog = teleop::test::slurp(dir + "/chromium.log");
    ASSERT_TRUE(std::regex_search(clog, m, std::regex("DevTools listening on ws://127\\.0\\.0\\.1:([0-9]+)/")));
    const auto devtools_port = static_cast<std::uint16_t>(std::stoi(m[1]));
    std::string page_target;
    for (const auto& t : json::parse(teleop::test::http_get(devtools_port, "/json/list").body))
      if (t.value("type", "") == "page")
        page_target =
            std::regex_replace(t.at("webSocketDebuggerUrl").get<std::string>(), std::regex("^ws://[^/]+"), "");
    ASSERT_FALSE(page_target.empty());
    page.emplace(devtools_port, page_target);
    ASSERT_TRUE(page->call("Page.navigate", {{"url", url}}).contains("result"));

    // Live, with samples counted, within 20 s.
    for (auto end = std::chrono::steady_clock::now() + 20s; std::chrono::steady_clock::now() < end;) {
      const json st =
          page->eval("document.getElementById('status') ? document.getElementById('status').textContent : ''");
      status = st.is_string() ? st.get<std::string>() : "";
      if (status.find("live") != std::string::npos && status.find("samples received") != std::string::npos &&
          status.find("samples received: 0 ") == std::string::npos)
        break;
      std::this_thread::sleep_for(200ms);
    }
    ready = status.find("live") != std::string::npos && status.find("samples received: 0 ") == std::string::npos;
  }
  ~LivePage() {
    if (page) (void)page->call("Browser.close");
    if (browser) {
      EXPECT_EQ(browser->wait_for(20s), 0) << teleop::test::slurp(dir + "/chromium.log");
    }
    if (session) session->stop();
    if (dash) {
      dash->signal(SIGINT);
      EXPECT_EQ(dash->wait_for(20s), 0) << teleop::test::slurp(dir + "/dashboard.log");
    }
  }
  std::string dir, qos_file;
  tp::QosProfile qos;
  std::optional<Proc> dash;
  std::optional<MovingSession> session;
  std::optional<Proc> browser;
  std::optional<DevToolsPage> page;
  std::string status;
  bool ready{false};
};

TEST(DashboardInChromium, PageGoesLiveShowsTheSessionsValuesAndTheyChange) {
  LivePage live("chromium", kDomain, {});
  ASSERT_TRUE(live.ready) << live.status;
  DevToolsPage& page = *live.page;

  // The table's leader seq, now and a second later: the page follows the session.
  const std::string seq_js =
      "(() => { for (const r of document.querySelectorAll('#now tr')) { const c = r.querySelectorAll('td');"
      " if (c.length > 1 && c[0].textContent === 'seq') return c[1].textContent; } return ''; })()";
  auto leader_seq = [&] {
    const json v = page.eval(seq_js);
    return v.is_string() && !v.get<std::string>().empty() && v.get<std::string>() != "-"
               ? std::stoll(v.get<std::string>())
               : -1LL;
  };
  long long first = -1;
  for (auto end = std::chrono::steady_clock::now() + 10s; first < 0 && std::chrono::steady_clock::now() < end;) {
    first = leader_seq();
    if (first < 0) std::this_thread::sleep_for(200ms);
  }
  ASSERT_GT(first, 0) << "the table shows the leader's seq";
  std::this_thread::sleep_for(1s);
  const long long second = leader_seq();
  EXPECT_GT(second, first + 50) << "200 Hz for a second, decimated: the page moved on";

  // Chart.js drew the session: points in the projections, the sync error and the storage.
  for (const char* chart : {"xy", "xz", "sync", "storage"}) {
    const json n = page.eval(std::string("(() => { const c = Chart.getChart('") + chart +
                             "'); return c ? c.data.datasets.reduce((a, d) => a + d.data.length, 0) : -1; })()");
    ASSERT_TRUE(n.is_number()) << chart;
    EXPECT_GT(n.get<int>(), 0) << chart;
  }

  const json shot = page.call("Page.captureScreenshot", {{"format", "png"}});
  const std::string png = base64_decode(shot.at("result").at("data").get<std::string>());
  ASSERT_GT(png.size(), 20000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  std::ofstream(live.dir + "/dashboard.png", std::ios::binary) << png;
}

// The mouse as the DevTools protocol delivers it to the page (the browser turns it into pointer
// events): integer CSS pixels of the viewport, the left button (named on a move while it is held,
// as a real drag reports it).
void mouse(DevToolsPage& page, const char* type, int x, int y, bool held) {
  const json r =
      page.call("Input.dispatchMouseEvent", {{"type", type},
                                             {"x", x},
                                             {"y", y},
                                             {"button", std::string(type) == "mouseMoved" && !held ? "none" : "left"},
                                             {"buttons", held ? 1 : 0},
                                             {"clickCount", 1}});
  ASSERT_TRUE(r.contains("result")) << r.dump();
}

// What the dashboard wrote on the command topic, as the leader would read it.
struct CommandTap {
  explicit CommandTap(int domain, const tp::QosProfile& qos)
      : part(tp::ParticipantOptions{tp::Vendor::cyclonedds, domain, std::nullopt, "test_command_tap", {}}),
        reader(
            part.make_reader<tp::OperatorCommand>(tp::topics::kOperatorCommand, qos.at_or_builtin(tp::kQosCommand))) {}
  // Everything received so far is appended to got; returns how many came.
  std::size_t drain() {
    std::size_t n = 0;
    for (tp::OperatorCommand c; reader.try_take(c); ++n) got.push_back(c);
    return n;
  }
  tp::Participant part;
  tp::Reader<tp::OperatorCommand> reader;
  std::vector<tp::OperatorCommand> got;
};

TEST(DashboardInChromium, MouseDragInTheXyViewSendsThePointersTargetHeldStillKeepsItsHeartbeatReleaseDisengages) {
  LivePage live("chromium-drag", kInputDomain, {"--allow-input"});
  ASSERT_TRUE(live.ready) << live.status;
  CommandTap tap(kInputDomain, live.qos);
  ASSERT_TRUE(tap.reader.wait_for_match(20s)) << teleop::test::slurp(live.dir + "/dashboard.log");
  DevToolsPage& page = *live.page;
  auto poll = [&](const std::string& js, std::chrono::seconds timeout) {
    for (auto end = std::chrono::steady_clock::now() + timeout; std::chrono::steady_clock::now() < end;) {
      if (page.eval(js) == json(true)) return true;
      std::this_thread::sleep_for(100ms);
    }
    return false;
  };
  // The server offered input and its Foxglove socket allows clientPublish; the leader's tip arrived.
  ASSERT_TRUE(
      poll("document.getElementById('input').style.display === '' && input.publish && leaderTip() !== null", 20s))
      << page.eval("document.getElementById('input_state').textContent").dump();
  // Centre of an element in viewport pixels, scrolled into view first.
  auto centre = [&](const std::string& id) {
    const json c = page.eval("(() => { const e = document.getElementById('" + id +
                             "'); e.scrollIntoView({block: 'center'}); const r = e.getBoundingClientRect();"
                             " return [Math.round(r.left + r.width / 2), Math.round(r.top + r.height / 2)]; })()");
    return std::pair<int, int>{c.at(0).get<int>(), c.at(1).get<int>()};
  };

  const auto [bx, by] = centre("control");
  mouse(page, "mousePressed", bx, by, true);
  mouse(page, "mouseReleased", bx, by, false);
  ASSERT_TRUE(poll("input.control === true", 5s)) << "a click on 'take control'";
  // Waits (up to 10 s: a loaded machine delays the page and DDS) until a command matching pred came.
  auto wait_command = [&](auto pred) {
    for (auto end = std::chrono::steady_clock::now() + 10s; std::chrono::steady_clock::now() < end;) {
      tap.drain();
      if (std::any_of(tap.got.begin(), tap.got.end(), pred)) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  };
  ASSERT_TRUE(wait_command([](const tp::OperatorCommand&) { return true; })) << "in control, released: heartbeats";
  for (const auto& c : tap.got) EXPECT_EQ(c.engaged, 0);

  // Press in the x-y projection and drag 60 px right and 40 px up in 10 steps.
  const auto [px, py] = centre("xy");
  tap.got.clear();
  mouse(page, "mousePressed", px, py, true);
  ASSERT_TRUE(poll("input.engaged === true", 5s)) << "pressed in the x-y view: the dead-man is held";
  for (int k = 1; k <= 10; ++k) mouse(page, "mouseMoved", px + 6 * k, py - 4 * k, true);
  const int ex = px + 60, ey = py - 40;
  // The target under the pointer, by the chart's own (frozen while dragging) axes.
  const json want = page.eval(
      "(() => { const c = Chart.getChart('xy'); const r = c.canvas.getBoundingClientRect(); return "
      "[c.scales.x.getValueForPixel(" +
      std::to_string(ex) + " - r.left), c.scales.y.getValueForPixel(" + std::to_string(ey) + " - r.top)]; })()");
  ASSERT_TRUE(want.is_array()) << want.dump();
  // Held still for 1 s: the page keeps saying engaged at its 30 ms period (the leader's silence
  // timeout is 0.1 s), so headless chromium must not throttle its timer.
  std::this_thread::sleep_for(300ms);
  tap.drain();
  const std::size_t before_still = tap.got.size();
  const auto still_start = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(1s);
  tap.drain();
  const double still_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - still_start).count();
  const std::size_t still = tap.got.size() - before_still;
  // Its rate is the machine's (the page's 30 ms timer in a renderer sharing 2 cores): printed, not
  // asserted. Below 10 per second the leader would see silence and hold, which is its safe side.
  EXPECT_GE(still, 1u) << "no heartbeat in " << still_s << " s held still";
  std::printf("held still: %zu commands in %.2f s\n", still, still_s);
  // Heartbeats the page sent before the press reached it say released; from the press on, all engaged.
  while (!tap.got.empty() && tap.got.front().engaged == 0) tap.got.erase(tap.got.begin());
  ASSERT_GE(tap.got.size(), 2u);
  int engaged = 0;
  for (const auto& c : tap.got) engaged += c.engaged;
  EXPECT_EQ(engaged, static_cast<int>(tap.got.size())) << "every command while the button is held says engaged";
  // The drag's intermediate positions went out as they came (pointermove sends), in order.
  double last_x = -1e9;
  int moved = 0;
  for (const auto& c : tap.got) {
    EXPECT_GE(c.target[0], last_x - 1e-12) << "dragging right: x never runs back";
    moved += c.target[0] > last_x + 1e-9 ? 1 : 0;
    last_x = c.target[0];
  }
  EXPECT_GE(moved, 5) << "distinct x targets during a 10-step drag";
  const auto& held = tap.got.back();
  EXPECT_DOUBLE_EQ(held.target[0], want.at(0).get<double>());
  EXPECT_DOUBLE_EQ(held.target[1], want.at(1).get<double>());
  EXPECT_DOUBLE_EQ(held.target[2], -1.0) << "z, not in this view, stays the leader's";
  EXPECT_EQ(held.dim, 3);

  // Let go: the next commands say released, at the same target (the leader holds there).
  mouse(page, "mouseReleased", ex, ey, false);
  ASSERT_TRUE(poll("input.engaged === false", 5s));
  const std::size_t before_release = tap.got.size();
  ASSERT_TRUE(wait_command([](const tp::OperatorCommand& c) { return c.engaged == 0; })) << "the release is sent";
  std::this_thread::sleep_for(200ms);
  tap.drain();
  std::size_t first_released = before_release;
  while (tap.got[first_released].engaged != 0) ++first_released;  // still-held ones sent before the release
  ASSERT_GT(tap.got.size(), first_released + 1) << "heartbeats go on after the release";
  for (std::size_t i = before_release; i < tap.got.size(); ++i) EXPECT_EQ(tap.got[i].target, held.target);
  for (std::size_t i = first_released; i < tap.got.size(); ++i) EXPECT_EQ(tap.got[i].engaged, 0);
  for (std::size_t i = 1; i < tap.got.size(); ++i) EXPECT_GT(tap.got[i].seq, tap.got[i - 1].seq);

  // Give control back: one last released command, then silence.
  const auto [cx, cy] = centre("control");  // scrolled away for the drag
  mouse(page, "mousePressed", cx, cy, true);
  mouse(page, "mouseReleased", cx, cy, false);
  ASSERT_TRUE(poll("input.control === false", 5s));
  const json sent = page.eval("input.sent");
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(page.eval("input.sent"), sent) << "the page sends nothing once control is given back";
  tap.drain();
  EXPECT_EQ(tap.got.back().engaged, 0);
}

}  // namespace
