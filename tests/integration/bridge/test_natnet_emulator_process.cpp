// teleop_natnet_emulator as a process: a unicast NatNet 3.1 stream of the spatial script,
// received by NatNetClient and turned into (theta, phi) by the spatial estimator.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <string>
#include <vector>

#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/natnet_client.hpp"
#include "teleop/testing/free_port.hpp"

extern char** environ;

namespace tb = teleop::bridge;
using namespace std::chrono_literals;

TEST(NatNetEmulatorProcess, SpatialScriptIsRecoveredFromRigidBodies) {
  const auto port = std::to_string(teleop::testing::free_udp_port());
  std::vector<std::string> args = {TELEOP_NATNET_EMULATOR,
                                   "--mode",
                                   "spatial",
                                   "--segments",
                                   "2",
                                   "--port",
                                   port,
                                   "--natnet-version",
                                   "3.1",
                                   "--rate",
                                   "100",
                                   "--noise",
                                   "0",
                                   "--amplitude",
                                   "0.6",
                                   "--period-s",
                                   "3",
                                   "--segment-length",
                                   "0.2",
                                   "--duration-s",
                                   "20"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);

  tb::NatNetConfig cc;
  cc.command_port = static_cast<std::uint16_t>(std::stoi(port));
  cc.connect_retry = 100ms;
  tb::NatNetClient client(cc);
  client.open();
  tb::ConfigurationEstimator est(tb::SpatialEstimatorConfig{{1, 2, 3}, {}});
  int checked = 0;
  double worst_theta = 0;
  const auto end = tb::Clock::now() + 2500ms;
  while (tb::Clock::now() < end) {
    tb::StampedFrame f;
    if (!client.poll(f, 5ms)) continue;
    est.update(f.frame, f.exposure_host_s);
    const auto& e = est.estimate(f.exposure_host_s);
    if (e.status != tb::EstimateStatus::kFresh) continue;
    // The script: theta_i = |0.6 sin(2 pi t / 3 + i)| + 0.05 > 0, so theta is never
    // ambiguous and its range is known.
    for (int i = 0; i < 2; ++i) {
      EXPECT_GE(e.q[2 * i], 0.05 - 5e-3);  // alpha-beta overshoot at turnarounds
      EXPECT_LE(e.q[2 * i], 0.65 + 5e-3);
      worst_theta = std::max(worst_theta, e.q[2 * i]);
    }
    ++checked;
  }
  ::kill(pid, SIGTERM);  // the process this test started, by its pid
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(client.server_info().has_value());
  EXPECT_EQ(client.server_info()->natnet.minor, 1);
  EXPECT_GT(checked, 100);
  EXPECT_GT(worst_theta, 0.4) << "the script should have swept theta";
  EXPECT_EQ(client.stats().parse_errors, 0u);
}
