// transport_netns_peer: one end of the two-host test, run inside a network namespace with
// `ip netns exec`. `pub` sends --count TaskSpaceState samples once a reader matched; `sub`
// exits 0 when it received all of them, complete and in order.
#include "teleop/transport/participant.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <thread>

namespace tp = teleop::transport;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"One end of the transport two-host test (run inside a network namespace)."};
  std::string role, dds, topic = "rt/test/transport/netns";
  int domain = 0, count = 100;
  double timeout_s = 20;
  app.add_option("role", role, "pub | sub")->required()->check(CLI::IsMember({"pub", "sub"}));
  app.add_option("--dds", dds, "fastdds | cyclonedds")->required()->check(CLI::IsMember({"fastdds", "cyclonedds"}));
  app.add_option("--domain", domain, "DDS domain id");
  app.add_option("--topic", topic, "topic name");
  app.add_option("--count", count, "samples (at most the reader ring's 1024)")->check(CLI::Range(1, 1024));
  app.add_option("--timeout", timeout_s, "seconds before giving up");
  CLI11_PARSE(app, argc, argv);

  tp::ParticipantOptions o;
  o.vendor = *tp::parse_vendor(dds);
  o.domain_id = domain;
  tp::TopicQos q;
  q.reliability = tp::Reliability::reliable;
  q.durability = tp::Durability::transient_local;
  q.history = tp::HistoryKind::keep_last;
  q.depth = count;
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  try {
    tp::Participant p(o);
    if (role == "pub") {
      auto w = p.make_writer<tp::TaskSpaceState>(topic, q);
      if (!w.wait_for_match(timeout)) {
        std::fprintf(stderr, "pub(%s): no reader matched within %.0f s\n", dds.c_str(), timeout_s);
        return 3;
      }
      for (int i = 1; i <= count; ++i) {
        tp::TaskSpaceState s;
        s.role = tp::Role::leader;
        s.dim = 3;
        s.seq = static_cast<std::uint64_t>(i);
        s.stamp_ns = tp::monotonic_ns();
        s.x = {0.001 * i, -0.002 * i, 0.5};
        if (!w.write(s)) std::fprintf(stderr, "pub(%s): write %d failed\n", dds.c_str(), i);
        std::this_thread::sleep_for(2ms);
      }
      // Stay until the reader is done (it unmatches when it exits) so reliable repairs can happen;
      // at most 3 s, since Fast DDS notices a Cyclone reader leaving only at its participant lease.
      const auto end = std::chrono::steady_clock::now() + 3s;
      while (w.matched() > 0 && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(10ms);
      std::printf("pub(%s): sent %d\n", dds.c_str(), count);
      return 0;
    }
    tp::ReaderOptions ro;
    ro.rules.expected_role = tp::Role::leader;
    // 1024 deep: the 64 of the default ring hold 128 ms of this stream, and a loaded host stalls
    // this process longer than that (the samples beyond were rejected as queue_full).
    auto r = p.make_reader<tp::TaskSpaceState, 1024>(topic, q, ro);
    int received = 0;
    bool in_order = true;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (received < count && std::chrono::steady_clock::now() < end) {
      tp::TaskSpaceState s;
      if (!r.try_take(s)) {
        std::this_thread::sleep_for(1ms);
        continue;
      }
      ++received;
      if (s.seq != static_cast<std::uint64_t>(received) || s.x[0] != 0.001 * received) in_order = false;
    }
    std::printf("sub(%s): received %d of %d, %s, rejected %llu\n", dds.c_str(), received, count,
                in_order ? "in order" : "OUT OF ORDER", static_cast<unsigned long long>(r.rejects().total_rejected()));
    return received == count && in_order ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s(%s): %s\n", role.c_str(), dds.c_str(), e.what());
    return 2;
  }
}
