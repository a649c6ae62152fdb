// Two "hosts": two network namespaces joined by a veth pair (links and addresses exist only
// inside them), a publisher in one and a subscriber in the other, all four vendor pairings.
// Also: both ends in a namespace whose only link is a loopback without MULTICAST.
// Skipped, with the reason, where namespaces cannot be created (not root, no CAP_SYS_ADMIN).
#include "support.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <future>

namespace tp = teleop::transport;
using namespace tp::testing;

namespace {

struct Result {
  int rc;
  std::string output;
};

Result run(const std::string& cmd) {
  Result r{-1, {}};
  FILE* f = ::popen((cmd + " 2>&1").c_str(), "r");
  if (f == nullptr) return r;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), f) != nullptr) r.output += buf.data();
  const int status = ::pclose(f);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class TransportTwoHosts : public ::testing::TestWithParam<Pairing> {
 protected:
  static void SetUpTestSuite() {
    const std::string id = std::to_string(::getpid());
    ns_a_ = "tpnsa" + id;
    ns_b_ = "tpnsb" + id;
    ns_lo_ = "tpnsl" + id;
    const std::string va = "tpva" + id, vb = "tpvb" + id;  // <= 15 chars (IFNAMSIZ)
    const std::vector<std::string> setup = {
        "ip netns add " + ns_a_,
        "ip netns add " + ns_b_,
        // Created directly inside the namespaces: nothing appears in the host's namespace.
        "ip link add " + va + " netns " + ns_a_ + " type veth peer name " + vb + " netns " + ns_b_,
        "ip -n " + ns_a_ + " addr add 10.231.0.1/24 dev " + va,
        "ip -n " + ns_b_ + " addr add 10.231.0.2/24 dev " + vb,
        "ip -n " + ns_a_ + " link set lo up",
        "ip -n " + ns_a_ + " link set lo multicast on",
        "ip -n " + ns_b_ + " link set lo up",
        "ip -n " + ns_b_ + " link set lo multicast on",
        "ip -n " + ns_a_ + " link set " + va + " multicast on up",
        "ip -n " + ns_b_ + " link set " + vb + " multicast on up",
        // A LAN host has a default route; without any, Fast DDS's multicast discovery sends fail
        // (ENETUNREACH) while Cyclone's, bound to the interface, work. Route multicast to the veth.
        "ip -n " + ns_a_ + " route add 224.0.0.0/4 dev " + va,
        "ip -n " + ns_b_ + " route add 224.0.0.0/4 dev " + vb,
        // A third namespace with nothing but a loopback without MULTICAST (Cyclone's
        // ParticipantIndex trap, see DDS_NOTES).
        "ip netns add " + ns_lo_,
        "ip -n " + ns_lo_ + " link set lo up",
    };
    for (const auto& cmd : setup) {
      const Result r = run(cmd);
      if (r.rc != 0) {
        skip_reason_ =
            "cannot create network namespaces (needs root / CAP_SYS_ADMIN): `" + cmd + "` failed: " + r.output;
        return;
      }
    }
  }
  static void TearDownTestSuite() {
    // Deleting a namespace deletes its end of the veth pair, and with it the other end.
    if (!ns_a_.empty()) (void)run("ip netns del " + ns_a_);
    if (!ns_b_.empty()) (void)run("ip netns del " + ns_b_);
    if (!ns_lo_.empty()) (void)run("ip netns del " + ns_lo_);
  }
  void SetUp() override {
    if (!skip_reason_.empty()) GTEST_SKIP() << skip_reason_;
  }
  static inline std::string ns_a_, ns_b_, ns_lo_, skip_reason_;
};

}  // namespace

TEST_P(TransportTwoHosts, PublisherInOneNamespaceReachesSubscriberInTheOther) {
  const std::string peer = TELEOP_NETNS_PEER;
  const std::string common = " --domain 7 --count 100 --timeout 25 --topic rt/test/transport/netns";
  auto sub = std::async(std::launch::async, [&] {
    return run("timeout 40 ip netns exec " + ns_b_ + " " + peer + " sub --dds " + tp::to_string(GetParam().reader) +
               common);
  });
  std::this_thread::sleep_for(200ms);
  const Result pub =
      run("timeout 40 ip netns exec " + ns_a_ + " " + peer + " pub --dds " + tp::to_string(GetParam().writer) + common);
  const Result s = sub.get();
  EXPECT_EQ(s.rc, 0) << s.output;
  EXPECT_EQ(pub.rc, 0) << pub.output;
  EXPECT_NE(s.output.find("received 100 of 100, in order, rejected 0"), std::string::npos) << s.output;
}

TEST_P(TransportTwoHosts, LoopbackWithoutMulticastStillDiscovers) {
  // Both ends on one host whose only interface is a loopback without the MULTICAST flag.
  const std::string peer = TELEOP_NETNS_PEER;
  const std::string common = " --domain 8 --count 50 --timeout 25 --topic rt/test/transport/lo";
  auto sub = std::async(std::launch::async, [&] {
    return run("timeout 40 ip netns exec " + ns_lo_ + " " + peer + " sub --dds " + tp::to_string(GetParam().reader) +
               common);
  });
  std::this_thread::sleep_for(200ms);
  const Result pub = run("timeout 40 ip netns exec " + ns_lo_ + " " + peer + " pub --dds " +
                         tp::to_string(GetParam().writer) + common);
  const Result s = sub.get();
  EXPECT_EQ(s.rc, 0) << s.output;
  EXPECT_EQ(pub.rc, 0) << pub.output;
  EXPECT_NE(s.output.find("received 50 of 50, in order, rejected 0"), std::string::npos) << s.output;
  const Result links = run("ip -n " + ns_lo_ + " -br link");
  EXPECT_EQ(links.output.find("MULTICAST"), std::string::npos) << links.output;
}

TEST_P(TransportTwoHosts, NamespacesSeeOnlyTheirOwnLinks) {
  // The test's premise: the peers can reach each other only through the veth pair.
  const Result a = run("ip -n " + ns_a_ + " -br link");
  EXPECT_EQ(a.rc, 0);
  EXPECT_EQ(a.output.find("eth0"), std::string::npos) << a.output;
  EXPECT_NE(a.output.find("tpva" + std::to_string(::getpid())), std::string::npos) << a.output;
  const Result host = run("ip -br link");
  EXPECT_EQ(host.output.find("tpva" + std::to_string(::getpid())), std::string::npos) << host.output;
}

INSTANTIATE_TEST_SUITE_P(AllPairings, TransportTwoHosts, ::testing::ValuesIn(all_pairings()), pairing_name);
