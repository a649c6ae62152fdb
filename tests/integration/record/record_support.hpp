// What the recorder, replay and dashboard integration tests share: a reliable deep QoS profile (so every
// sample can be counted), deterministic leader samples, a publisher of them, the recorder as a
// child process and its log.
#pragma once

#include <gtest/gtest.h>

#include "../node/proc.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/topics.hpp"

#include <chrono>
#include <ctime>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace teleop::test {

namespace tp = teleop::transport;
using namespace std::chrono_literals;

inline std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// The built-in profile with a reliable, deep state class: once both sides have matched, every
// sample arrives, so the test can count them exactly.
inline std::string write_test_qos(const std::string& dir, int state_depth = 2000) {
  const std::string path = dir + "/qos.yaml";
  std::ofstream f(path);
  f << "qos:\n";
  auto cls = [&](const char* name, const char* rel, const char* dur, int depth) {
    f << "  " << name << ":\n    reliability: " << rel << "\n    durability: " << dur
      << "\n    history: keep_last\n    depth: " << depth
      << "\n    deadline_ms: infinite\n    liveliness: automatic\n    lease_ms: infinite\n";
  };
  cls("state", "reliable", "volatile", state_depth);
  cls("announce", "reliable", "transient_local", 1);
  cls("monitor", "reliable", "volatile", 16);
  cls("clock_sync", "best_effort", "volatile", 8);
  cls("ping", "best_effort", "volatile", 16);
  return path;
}

inline tp::TaskSpaceState make_state(std::uint64_t seq, std::uint32_t session) {
  tp::TaskSpaceState s;
  s.role = tp::Role::leader;
  s.session_id = session;
  s.seq = seq;
  s.stamp_ns = 1'000'000'000LL + static_cast<std::int64_t>(seq) * 1'000'000;
  s.period_ns = 1'000'000;
  s.dim = 3;
  s.x = {0.1 * static_cast<double>(seq), -0.2, 1.5 + 1e-3 * static_cast<double>(seq)};
  s.xdot = {1e-7 * static_cast<double>(seq), 2.0, -3.25};
  s.force = {0.5, -0.5, static_cast<double>(seq) / 3.0};
  for (std::size_t i = 0; i < s.storage.size(); ++i)
    s.storage[i] = static_cast<double>(seq) + 0.125 * static_cast<double>(i);
  s.storage_count = 8;
  s.energy_in = 0.01 * static_cast<double>(seq);
  return s;
}

inline tp::SessionAnnounce make_announce(std::uint32_t session) {
  tp::SessionAnnounce a;
  a.role = tp::Role::leader;
  a.session_id = session;
  a.dim = 3;
  a.control_rate_hz = 1000;
  a.lambda = 2.5;
  a.k_r = 4;
  a.k_J = 1.5;
  a.Tbar_r = 0.3;
  a.Tbar_s = 0.4;
  tp::set_model_name(a, "elbow3_sim");
  return a;
}

inline bool log_contains(const std::string& log, const std::string& what) {
  return slurp(log).find(what) != std::string::npos;
}

inline bool wait_for_log(const std::string& log, const std::string& what, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (log_contains(log, what)) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

inline std::optional<nlohmann::json> summary_of(const std::string& log) {
  std::istringstream in(slurp(log));
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("\"teleop_record\":") != std::string::npos && !line.empty() && line.front() == '{')
      return nlohmann::json::parse(line);
  }
  return std::nullopt;
}

// A leader's state and announce writers on one vendor and domain.
struct Publisher {
  Publisher(tp::Vendor v, int domain, const tp::QosProfile& qos)
      : p([&] {
          tp::ParticipantOptions o;
          o.vendor = v;
          o.domain_id = domain;
          o.name = "test_record_pub";
          return o;
        }()),
        state(p.make_writer<tp::TaskSpaceState>(tp::topics::kLeaderState, qos.at(tp::kQosState))),
        announce(p.make_writer<tp::SessionAnnounce>(tp::topics::kLeaderAnnounce, qos.at(tp::kQosAnnounce))) {}
  tp::Participant p;
  tp::Writer<tp::TaskSpaceState> state;
  tp::Writer<tp::SessionAnnounce> announce;
};

#ifdef TELEOP_RECORD_EXE  // the tests that run teleop_record (the dashboard's test does not)
inline const std::string kRecord = TELEOP_RECORD_EXE;

// The recorder as a child process, ready once its readers of `sources` matched the publishers.
struct Recorder {
  Recorder(const std::string& dir, const std::vector<std::string>& args) : log(dir + "/record.log") {
    std::vector<std::string> argv = {kRecord};
    argv.insert(argv.end(), args.begin(), args.end());
    proc = std::make_unique<Proc>(argv, log);
  }
  [[nodiscard]] bool wait_matched(const std::string& topic, tp::Vendor v, int domain) const {
    return wait_for_log(
        log, std::string("matched ") + topic + " (" + tp::to_string(v) + " domain " + std::to_string(domain) + ")",
        20s);
  }
  std::string log;
  std::unique_ptr<Proc> proc;
};
#endif

inline void publish(Publisher& pub, std::uint32_t session, std::uint64_t n, std::chrono::microseconds gap) {
  ASSERT_TRUE(pub.announce.write(make_announce(session)));
  for (std::uint64_t k = 1; k <= n; ++k) {
    ASSERT_TRUE(pub.state.write(make_state(k, session)));
    std::this_thread::sleep_for(gap);
  }
}

}  // namespace teleop::test
