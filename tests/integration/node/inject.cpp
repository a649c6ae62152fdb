// Test publisher for the node integration tests. Modes:
//   leader-bad  : poses as a compatible leader on --domain (announce from --config) and sends a
//                 valid 1 kHz state stream with a few non-finite, out-of-range, duplicated and
//                 too-late samples mixed in (--bad N of each), for --seconds.
//   stream      : sends leader states on --domain and follower states on --domain2 at 1 kHz
//                 (traffic for the delay emulator's statistics), for --seconds.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <thread>

#include "teleop/node/compat.hpp"
#include "teleop/runtime/periodic_loop.hpp"
#include "teleop/sim/scenario.hpp"
#include "teleop/transport/participant.hpp"
#include "teleop/transport/topics.hpp"

using namespace teleop;

namespace {
std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"node test publisher"};
  std::string mode, config, dds = "fastdds", dds2 = "cyclonedds";
  int domain = 0, domain2 = 1, bad = 5;
  double seconds = 5.0;
  app.add_option("--mode", mode)->required()->check(CLI::IsMember({"leader-bad", "stream"}));
  app.add_option("--config", config);
  app.add_option("--dds", dds);
  app.add_option("--dds2", dds2);
  app.add_option("--domain", domain);
  app.add_option("--domain2", domain2);
  app.add_option("--bad", bad);
  app.add_option("--seconds", seconds);
  CLI11_PARSE(app, argc, argv);

  transport::ParticipantOptions po;
  po.vendor = *transport::parse_vendor(dds);
  po.domain_id = domain;
  transport::Participant p(po);
  const auto qos = transport::default_qos_profile();
  auto lw = p.make_writer<transport::TaskSpaceState>(transport::topics::kLeaderState, qos.at("state"));
  std::optional<transport::Participant> p2;
  std::optional<transport::Writer<transport::TaskSpaceState>> fw;
  std::optional<transport::Writer<transport::SessionAnnounce>> aw;
  int nx = 3;
  if (mode == "leader-bad") {
    const sim::Scenario sc = sim::load_scenario(config);
    aw.emplace(p.make_writer<transport::SessionAnnounce>(transport::topics::kLeaderAnnounce, qos.at("announce")));
    (void)aw->write(node::make_announce(sc, transport::Role::leader, 0, nx));
    if (!lw.wait_for_match(std::chrono::seconds(20))) {
      std::fprintf(stderr, "inject: no follower matched\n");
      return 4;
    }
  } else {
    transport::ParticipantOptions po2;
    po2.vendor = *transport::parse_vendor(dds2);
    po2.domain_id = domain2;
    p2.emplace(po2);
    fw.emplace(p2->make_writer<transport::TaskSpaceState>(transport::topics::kFollowerState, qos.at("state")));
    if (!lw.wait_for_match(std::chrono::seconds(20)) || !fw->wait_for_match(std::chrono::seconds(20))) {
      std::fprintf(stderr, "inject: relay not matched\n");
      return 4;
    }
  }
  const std::int64_t period = 1'000'000;
  runtime::PeriodicLoop loop(period);
  loop.start();
  const auto n = static_cast<std::uint64_t>(seconds * 1000);
  const std::int64_t rt_off = realtime_ns() - runtime::monotonic_ns();
  std::int64_t first = 0;
  int sent_bad[4] = {0, 0, 0, 0};
  for (std::uint64_t k = 0; k < n; ++k) {
    (void)loop.wait_next();
    if (k == 0) first = loop.deadline_ns();
    transport::TaskSpaceState s{};
    s.role = transport::Role::leader;
    s.seq = 1 + static_cast<std::uint64_t>((loop.deadline_ns() - first) / period);
    s.stamp_ns = loop.deadline_ns() + rt_off;
    s.period_ns = period;
    s.dim = static_cast<std::uint8_t>(nx);
    s.x = {0.2, -0.1, -1.8};
    (void)lw.write(s);
    if (fw) {
      transport::TaskSpaceState f = s;
      f.role = transport::Role::follower;
      (void)fw->write(f);
      continue;
    }
    // After 3 s (the follower's session is running), one bad sample every 50 ms, in turn.
    if (k < 3000 || k % 50 != 0) continue;
    const int kind = static_cast<int>((k / 50) % 4);
    if (sent_bad[kind] >= bad) continue;
    transport::TaskSpaceState b = s;
    switch (kind) {
      case 0:
        b.x[0] = std::numeric_limits<double>::quiet_NaN();
        ++b.seq;
        break;  // non-finite
      case 1:
        b.x[1] = 1e6;
        ++b.seq;
        break;  // out of range
      case 2:
        break;  // duplicate of s
      case 3:
        b.stamp_ns -= 5'000'000'000;
        break;  // 5 s old: too late
    }
    (void)lw.write(b);
    ++sent_bad[kind];
  }
  std::printf("inject: sent %llu samples, bad %d/%d/%d/%d\n", static_cast<unsigned long long>(n), sent_bad[0],
              sent_bad[1], sent_bad[2], sent_bad[3]);
  return 0;
}
