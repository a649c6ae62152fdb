// teleop_ping end to end: a pong and a ping as separate processes print the documented JSON
// line; a ping and a pong in different modes refuse to measure; --help explains.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

const std::string kPing = TELEOP_PING_EXE;

// A private domain per test process: ping topics are fixed names.
std::string domain() { return std::to_string(100 + ::getpid() % 100); }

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

// A background pong, stopped with SIGTERM when the test ends.
class Pong {
 public:
  explicit Pong(std::vector<std::string> args) {
    args.insert(args.begin(), {kPing, "pong", "--domain", domain(), "--duration", "60"});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, kPing.c_str(), nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~Pong() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  [[nodiscard]] bool started() const { return pid_ > 0; }

 private:
  pid_t pid_{-1};
};

}  // namespace

TEST(TransportPingCli, PingPrintsOneJsonLineWithTheDocumentedFields) {
  Pong pong({"--dds", "cyclonedds"});
  ASSERT_TRUE(pong.started());
  const Result r = run(kPing + " ping --dds fastdds --domain " + domain() + " --rate 1000 --samples 300 --json");
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("mode"), "transport");
  EXPECT_EQ(j.at("ping_dds"), "fastdds");
  EXPECT_EQ(j.at("pong_dds"), "cyclonedds");  // learnt from the replies, not from an option
  EXPECT_EQ(j.at("samples"), 300);
  const int lost = j.at("lost");
  EXPECT_LT(lost, 300);
  const auto& rtt = j.at("rtt_us");
  const double p50 = rtt.at("p50"), p90 = rtt.at("p90"), p99 = rtt.at("p99"), max = rtt.at("max");
  EXPECT_GT(p50, 0.0);
  EXPECT_LE(p50, p90);
  EXPECT_LE(p90, p99);
  EXPECT_LE(p99, max);
}

TEST(TransportPingCli, RawPingAgainstRawPongWorksAcrossVendors) {
  Pong pong({"--dds", "fastdds", "--raw", "--reliable"});
  ASSERT_TRUE(pong.started());
  const Result r =
      run(kPing + " ping --dds cyclonedds --raw --reliable --domain " + domain() + " --samples 100 --json");
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j.at("mode"), "raw");
  EXPECT_EQ(j.at("pong_dds"), "fastdds");
  EXPECT_EQ(j.at("samples"), 100);
}

TEST(TransportPingCli, InterleavedPingReportsBothModesFromOneRun) {
  Pong pong({"--dds", "cyclonedds", "--both"});
  ASSERT_TRUE(pong.started());
  const Result r = run(kPing + " ping --dds fastdds --interleave --domain " + domain() + " --samples 100 --json");
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto nl = r.output.find('\n');
  ASSERT_NE(nl, std::string::npos) << r.output;
  const auto first = nlohmann::json::parse(r.output.substr(0, nl));
  const auto second = nlohmann::json::parse(r.output.substr(nl + 1));
  EXPECT_EQ(first.at("mode"), "transport");
  EXPECT_EQ(second.at("mode"), "raw");
  EXPECT_EQ(first.at("samples"), 100);
  EXPECT_EQ(second.at("samples"), 100);
  EXPECT_EQ(second.at("pong_dds"), "cyclonedds");
}

TEST(TransportPingCli, PingInAnotherModeThanThePongRefusesWithAReason) {
  Pong pong({"--dds", "cyclonedds"});  // transport mode
  ASSERT_TRUE(pong.started());
  const Result r = run(kPing + " ping --dds cyclonedds --raw --match-timeout 2 --domain " + domain() + " --samples 10");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("same mode"), std::string::npos) << r.output;
}

TEST(TransportPingCli, ReliabilityMismatchIsReportedWithThePolicy) {
  Pong pong({"--dds", "fastdds"});  // best effort
  ASSERT_TRUE(pong.started());
  const Result r =
      run(kPing + " ping --dds cyclonedds --reliable --match-timeout 3 --domain " + domain() + " --samples 10");
  EXPECT_EQ(r.rc, 2) << r.output;
  EXPECT_NE(r.output.find("policy RELIABILITY"), std::string::npos) << r.output;
}

TEST(TransportPingCli, HelpExplainsModesAndRejectsUnknownVendor) {
  const Result help = run(kPing + " ping --help");
  EXPECT_EQ(help.rc, 0);
  EXPECT_NE(help.output.find("--raw"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("--json"), std::string::npos) << help.output;
  const Result bad = run(kPing + " ping --dds opendds");
  EXPECT_NE(bad.rc, 0);
}
