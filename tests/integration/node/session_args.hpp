// Command lines of the node integration tests: teleop_delay between a Fast DDS leader domain
// and a Cyclone DDS follower domain, and a node on the spatial_rtsbt scenario (the executables'
// paths come from the test target's compile definitions).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "proc.hpp"

namespace teleop::test {

inline const std::string kLeaderExe = TELEOP_LEADER_EXE;
inline const std::string kFollowerExe = TELEOP_FOLLOWER_EXE;
inline const std::string kDelayExe = TELEOP_DELAY_EXE;
inline const std::string kRoot = TELEOP_SOURCE_DIR;
inline const std::string kScenario = kRoot + "/sim/scenarios/spatial_rtsbt.yaml";

// profile: a path, or a file name under deploy/profiles/. json: the relay's statistics file (optional).
inline std::vector<std::string> relay(const std::string& profile, int ld, int fd, const std::string& json = {}) {
  const std::string path = profile.find('/') == std::string::npos ? kRoot + "/deploy/profiles/" + profile : profile;
  std::vector<std::string> a{kDelayExe,          "--profile",      path,         "--leader-domain",
                             std::to_string(ld), "--leader-dds",   "fastdds",    "--follower-domain",
                             std::to_string(fd), "--follower-dds", "cyclonedds", "-q"};
  if (!json.empty()) a.insert(a.end(), {"--json", json});
  return a;
}

inline std::vector<std::string> node(const std::string& exe, const std::string& dds, int domain, const std::string& log,
                                     const std::string& duration, std::vector<std::string> extra = {},
                                     const std::string& scenario = kScenario) {
  std::vector<std::string> a{
      exe,     "--config", scenario,     "--dds",  dds,          "--domain",       std::to_string(domain),
      "--log", log,        "--duration", duration, "--no-plots", "--peer-timeout", "40"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The relay, a Cyclone DDS follower and a Fast DDS leader with the same node options; returns when
// both nodes ended (each must exit 0) and the relay was stopped. Logs in dir/{delay,f,l}.log.
inline void run_through_relay(const std::string& dir, const std::string& profile, int ld, int fd,
                              const std::string& duration, const std::vector<std::string>& extra,
                              const std::string& json = {}) {
  Proc d(relay(profile, ld, fd, json), dir + "/delay.log");
  Proc f(node(kFollowerExe, "cyclonedds", fd, dir + "/f", duration, extra), dir + "/f.log");
  Proc l(node(kLeaderExe, "fastdds", ld, dir + "/l", duration, extra), dir + "/l.log");
  ASSERT_EQ(l.wait_for(std::chrono::seconds(90)), 0) << slurp(dir + "/l.log");
  ASSERT_EQ(f.wait_for(std::chrono::seconds(30)), 0) << slurp(dir + "/f.log");
  d.signal(SIGTERM);
  EXPECT_EQ(d.wait_for(std::chrono::seconds(10)), 0);
}

}  // namespace teleop::test
