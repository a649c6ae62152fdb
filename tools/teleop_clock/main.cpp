// teleop_clock: the NTP-style clock-offset estimate between two hosts, over the project's own
// DDS transport (ClockSync on rt/teleop/clock/request and .../reply). `serve` answers requests
// with its receive and send times (t2, t3); `probe` sends requests (t1), stamps each reply on
// arrival (t4), and feeds core/delay's ClockOffsetEstimator (min filter over the window), so
// it reports the offset (local - remote) with its uncertainty (half the chosen round trip plus
// the drift bound). A constant path asymmetry is invisible to any two-way method (docs/delay.md,
// "residual"). Clocks: CLOCK_REALTIME, the clock the nodes stamp their states with.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <optional>
#include <thread>

#include "teleop/delay/clock_offset.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/topics.hpp"

namespace tp = teleop::transport;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

tp::ParticipantOptions participant(const std::string& dds, int domain) {
  tp::ParticipantOptions o;
  o.vendor = *tp::parse_vendor(dds);
  o.domain_id = domain;
  o.name = "teleop_clock";
  return o;
}

tp::TopicQos clock_qos(const std::string& qos_file) {
  const tp::QosProfile p = qos_file.empty() ? tp::default_qos_profile() : tp::load_qos_profile(qos_file);
  return p.at(tp::kQosClockSync);
}

// Replies from the listener thread: t2 and t3 on this clock (+ an optional artificial offset,
// to test a probe against a host whose clock is known to be off).
int serve(const std::string& dds, int domain, const std::string& qos_file, double offset_ms, double duration_s) {
  tp::Participant part(participant(dds, domain));
  const tp::TopicQos qos = clock_qos(qos_file);
  auto writer = part.make_writer<tp::ClockSync>(tp::topics::kClockReply, qos);
  const auto off = static_cast<std::int64_t>(offset_ms * 1e6);
  std::atomic<std::uint64_t> answered{0};
  tp::ReaderOptions ro;
  ro.rules.expected_role = tp::Role::leader;  // the prober asks as the leader does
  ro.queue = false;
  auto reader = part.make_reader<tp::ClockSync>(tp::topics::kClockRequest, qos, ro, [&](const tp::ClockSync& rq) {
    tp::ClockSync r = rq;
    r.role = tp::Role::follower;
    r.t2_ns = realtime_ns() + off;
    r.t3_ns = realtime_ns() + off;
    if (writer.write(r)) answered.fetch_add(1, std::memory_order_relaxed);
  });
  std::printf("teleop_clock serve: %s domain %d, artificial offset %.3f ms\n", dds.c_str(), domain, offset_ms);
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
  while (!g_stop.load() && (duration_s <= 0 || std::chrono::steady_clock::now() < end))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::printf("teleop_clock serve: answered %llu requests\n", static_cast<unsigned long long>(answered.load()));
  return 0;
}

int probe(const std::string& dds, int domain, const std::string& qos_file, double rate_hz, int count,
          double match_timeout_s, bool json) {
  tp::Participant part(participant(dds, domain));
  const tp::TopicQos qos = clock_qos(qos_file);
  auto writer = part.make_writer<tp::ClockSync>(tp::topics::kClockRequest, qos);
  teleop::delay::ClockOffsetConfig cfg;
  cfg.window = static_cast<std::size_t>(std::max(4, count));
  teleop::delay::ClockOffsetEstimator est(cfg);
  std::atomic<std::uint64_t> replies{0}, rejected{0};
  std::mutex est_mutex;  // the listener adds, the main thread reads at the end (not a real-time path)
  tp::ReaderOptions ro;
  ro.rules.expected_role = tp::Role::follower;
  ro.queue = false;
  auto reader = part.make_reader<tp::ClockSync>(tp::topics::kClockReply, qos, ro, [&](const tp::ClockSync& r) {
    const std::int64_t t4 = realtime_ns();
    std::lock_guard lock(est_mutex);
    if (est.add(r.t1_ns, r.t2_ns, r.t3_ns, t4) == teleop::delay::OffsetSampleStatus::kAccepted)
      replies.fetch_add(1, std::memory_order_relaxed);
    else
      rejected.fetch_add(1, std::memory_order_relaxed);
  });
  const auto match_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(match_timeout_s);
  while ((writer.matched() == 0 || reader.matched() == 0) && std::chrono::steady_clock::now() < match_end && !g_stop)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (writer.matched() == 0 || reader.matched() == 0) {
    std::fprintf(
        stderr,
        "teleop_clock probe: no server matched within %.1f s (is `teleop_clock serve` running on %s domain %d?)\n",
        match_timeout_s, dds.c_str(), domain);
    return 4;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the reply path's discovery settles too
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < count && !g_stop; ++i) {
    tp::ClockSync rq;
    rq.role = tp::Role::leader;
    rq.id = static_cast<std::uint64_t>(i + 1);
    rq.t1_ns = realtime_ns();
    (void)writer.write(rq);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // last replies
  std::optional<teleop::delay::OffsetEstimate> e;
  {
    std::lock_guard lock(est_mutex);
    e = est.estimate(realtime_ns());
  }
  nlohmann::json j = {{"dds", dds},
                      {"domain", domain},
                      {"requests", count},
                      {"replies", replies.load()},
                      {"rejected", rejected.load()}};
  if (e) {
    j["offset_s"] = static_cast<double>(e->offset_ns) * 1e-9;
    j["uncertainty_s"] = e->uncertainty_s;
    j["round_trip_s"] = e->round_trip_s;
    j["samples"] = e->samples;
  } else {
    j["offset_s"] = nullptr;
  }
  if (json) {
    std::printf("%s\n", j.dump().c_str());
  } else if (e) {
    std::printf("offset (local - remote) %+.3f ms +- %.3f ms (best round trip %.3f ms, %zu of %d exchanges)\n",
                static_cast<double>(e->offset_ns) * 1e-6, e->uncertainty_s * 1e3, e->round_trip_s * 1e3, e->samples,
                count);
  } else {
    std::printf("no estimate: %llu replies of %d requests\n", static_cast<unsigned long long>(replies.load()), count);
  }
  return e ? 0 : 5;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Clock offset between two hosts over DDS (NTP-style ping-pong, min filter): `serve` on one host, "
      "`probe` on the other. Exit: 0 estimate, 2 usage, 4 no server, 5 too few replies, 6 DDS error."};
  std::string dds = "cyclonedds", qos_file;
  int domain = 0;
  app.add_option("--dds", dds, "DDS vendor")->check(CLI::IsMember({"fastdds", "cyclonedds"}))->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--qos", qos_file, "QoS profile YAML (class clock_sync; default: built-in)")->check(CLI::ExistingFile);
  auto* s = app.add_subcommand("serve", "answer clock requests");
  double offset_ms = 0.0, duration_s = 0.0;
  s->add_option("--offset-ms", offset_ms, "add this to the served clock (test a probe against a known offset)");
  s->add_option("--duration", duration_s, "stop after this many seconds (0: until SIGINT/SIGTERM)");
  auto* p = app.add_subcommand("probe", "estimate the offset to a server");
  double rate = 20.0, match_timeout = 15.0;
  int count = 100;
  bool json = false;
  p->add_option("--rate", rate, "requests per second")->check(CLI::Range(0.1, 1000.0))->capture_default_str();
  p->add_option("--count", count, "requests")->check(CLI::Range(4, 100000))->capture_default_str();
  p->add_option("--match-timeout", match_timeout, "seconds to wait for a server")->capture_default_str();
  p->add_flag("--json", json, "one JSON line instead of the sentence");
  app.require_subcommand(1);
  s->fallthrough();  // --dds / --domain / --qos may follow the subcommand name too
  p->fallthrough();
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    if (s->parsed()) return serve(dds, domain, qos_file, offset_ms, duration_s);
    return probe(dds, domain, qos_file, rate, count, match_timeout, json);
  } catch (const tp::TransportError& e) {
    std::fprintf(stderr, "teleop_clock: transport: %s\n", e.what());
    return 6;
  } catch (const tp::QosConfigError& e) {
    std::fprintf(stderr, "teleop_clock: %s\n", e.what());
    return 2;
  }
}
