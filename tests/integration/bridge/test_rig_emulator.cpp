// The rig in emulation, across processes: teleop_pneumatic_emulator (board on a pty + plant +
// NatNet server) driven through PneumaticLink, observed through NatNetClient and the
// configuration estimator; a curvature loop closed through both links tracks its setpoints.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/hardware_plant.hpp"
#include "teleop/bridge/natnet_client.hpp"
#include "teleop/bridge/pneumatic_link.hpp"
#include "teleop/bridge/torque_map.hpp"
#include "teleop/emulators/rig_geometry.hpp"
#include "teleop/testing/free_port.hpp"

extern char** environ;

namespace tb = teleop::bridge;
namespace em = teleop::emulators;
using namespace std::chrono_literals;

namespace {

class EmulatorProcess {
 public:
  explicit EmulatorProcess(std::vector<std::string> args) {
    std::vector<char*> argv;
    args.insert(args.begin(), TELEOP_PNEUMATIC_EMULATOR);
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (::posix_spawn(&pid_, argv[0], nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~EmulatorProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);  // only the process this test started, by its pid
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  [[nodiscard]] bool running() const { return pid_ > 0; }

 private:
  pid_t pid_{-1};
};

struct Rig {
  std::string link = (std::filesystem::temp_directory_path() / ("teleop_rig_" + std::to_string(::getpid()))).string();
  std::uint16_t port = teleop::testing::free_udp_port();
  EmulatorProcess emulator{{"--link", link, "--segments", "2", "--boot-delay-ms", "200", "--natnet", "--natnet-port",
                            std::to_string(port), "--rate", "120", "--noise", "0.0001", "--duration-s", "30"}};
  tb::PneumaticLink link_{[this] {
    tb::PneumaticConfig c;
    c.device = link;
    c.board = {100, 200, 1450, TPU_DUTY_FULL, 1000, 2};
    c.reopen_interval = 100ms;
    return c;
  }()};
  tb::NatNetClient mocap{[this] {
    tb::NatNetConfig c;
    c.command_port = port;
    return c;
  }()};
  tb::ConfigurationEstimator estimator{[] {
    tb::PlanarEstimatorConfig c;
    em::RigGeometry g;
    for (int k = 0; k <= 2; ++k) c.clusters.push_back({em::backbone_marker_id(g, k), em::lateral_marker_id(g, k)});
    return c;
  }()};

  bool start() {
    if (!emulator.running()) return false;
    for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i) std::this_thread::sleep_for(20ms);
    mocap.open();
    return link_.connect(tb::Clock::now() + 5s);
  }
  // Services both links for `d`, calling `control(q, now)` at every fresh estimate.
  template <class F>
  void run(std::chrono::milliseconds d, F&& control) {
    const auto end = tb::Clock::now() + d;
    while (tb::Clock::now() < end) {
      link_.service(tb::Clock::now());
      tb::StampedFrame f;
      if (mocap.poll(f, 2ms)) {
        estimator.update(f.frame, f.exposure_valid ? f.exposure_host_s : tb::to_seconds(f.received));
        const auto& e = estimator.estimate(tb::to_seconds(tb::Clock::now()));
        if (e.status == tb::EstimateStatus::kFresh) control(e, tb::Clock::now());
      }
    }
  }
};

}  // namespace

TEST(RigEmulator, DutiesBendTheSegmentAndMocapSeesIt) {
  Rig rig;
  ASSERT_TRUE(rig.start()) << "link state " << tb::to_string(rig.link_.state());
  const double duty[2] = {0.6, -0.4};
  rig.run(2000ms,
          [&](const tb::ConfigurationEstimate&, tb::Clock::time_point now) { (void)rig.link_.send_duties(duty, now); });
  const auto& e = rig.estimator.estimate(tb::to_seconds(tb::Clock::now()));
  EXPECT_GT(e.q[0], 0.3);
  EXPECT_LT(e.q[1], -0.2);
  EXPECT_GT(rig.link_.telemetry().pressure_kpa[0], 50.0);  // compartment A of segment 0 filled
  EXPECT_LT(rig.link_.telemetry().pressure_kpa[1], 1.0);   // its B compartment stays vented
  EXPECT_EQ(rig.link_.telemetry().fault_bits, 0);
  EXPECT_EQ(rig.mocap.stats().parse_errors, 0u);
}

TEST(RigEmulator, HostSilenceVentsAndThePlantRelaxes) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  const double duty[2] = {0.8, 0.8};
  rig.run(1200ms,
          [&](const tb::ConfigurationEstimate&, tb::Clock::time_point now) { (void)rig.link_.send_duties(duty, now); });
  const double bent = rig.estimator.estimate(tb::to_seconds(tb::Clock::now())).q[0];
  ASSERT_GT(bent, 0.4);
  // Stop servicing the serial link entirely: only the mocap keeps running.
  const auto end = tb::Clock::now() + 2000ms;
  while (tb::Clock::now() < end) {
    tb::StampedFrame f;
    if (rig.mocap.poll(f, 2ms)) rig.estimator.update(f.frame, f.exposure_host_s);
  }
  EXPECT_LT(std::abs(rig.estimator.estimate(tb::to_seconds(tb::Clock::now())).q[0]), 0.1);
  rig.link_.service(tb::Clock::now(), 50ms);
  rig.link_.service(tb::Clock::now(), 50ms);
  EXPECT_EQ(rig.link_.telemetry().fault_bits, TPU_FAULT_HOST_SILENT);
}

TEST(RigEmulator, CurvatureLoopThroughBothLinksTracksSetpoints) {
  Rig rig;
  ASSERT_TRUE(rig.start());
  // The fitted calibration as feed-forward (tau = k q*, k = 1) plus PI on the mocap
  // estimate: the follower's torque path with a trivial law in place of RTSBT.
  const tb::TorqueToPwm map(tb::load_calibration(std::string(TELEOP_BRIDGE_CONFIG_DIR) + "/calibration_emulated.yaml"));
  const double setpoint[2] = {0.35, -0.25};
  double integral[2] = {0, 0};
  double last_t = 0, err_sum[2] = {0, 0};
  int err_n = 0;
  const double t_start = tb::to_seconds(tb::Clock::now());
  rig.run(5000ms, [&](const tb::ConfigurationEstimate& e, tb::Clock::time_point now) {
    const double t = tb::to_seconds(now);
    const double dt = last_t > 0 ? std::min(t - last_t, 0.05) : 0.0;
    last_t = t;
    double duty[2];
    for (int i = 0; i < 2; ++i) {
      const double err = setpoint[i] - e.q[i];
      integral[i] = std::clamp(integral[i] + 2.0 * err * dt, -0.3, 0.3);
      duty[i] = map.duty(i, setpoint[i] + 0.5 * err + integral[i]);
      if (t - t_start > 4.0) err_sum[i] += std::abs(err);
    }
    if (t - t_start > 4.0) ++err_n;
    (void)rig.link_.send_duties(duty, now);
  });
  ASSERT_GT(err_n, 10) << "too few mocap frames in the last second";
  // Stated tolerance: mean |error| over the last second within 0.03 rad, the plant's
  // hysteresis half-width.
  EXPECT_LT(err_sum[0] / err_n, 0.03);
  EXPECT_LT(err_sum[1] / err_n, 0.03);
  std::printf("mean |error| over the last second: %.4f %.4f rad (%d frames)\n", err_sum[0] / err_n, err_sum[1] / err_n,
              err_n);
}

TEST(RigEmulator, HardwarePlantFromConfigFileHoldsTorqueOverStiffness) {
  // The follower's view: one config file, torques in, configuration out. With the fitted
  // calibration, tau = k q* should settle near q* (open loop: within the hysteresis and fit).
  const std::string link =
      (std::filesystem::temp_directory_path() / ("teleop_hw_" + std::to_string(::getpid()))).string();
  const auto port = teleop::testing::free_udp_port();
  EmulatorProcess emulator({"--link", link, "--boot-delay-ms", "200", "--natnet", "--natnet-port", std::to_string(port),
                            "--duration-s", "30"});
  ASSERT_TRUE(emulator.running());
  auto cfg = tb::load_hardware_config(std::string(TELEOP_BRIDGE_CONFIG_DIR) + "/rig_emulated.yaml");
  cfg.serial.device = link;
  cfg.natnet.command_port = port;
  for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i) std::this_thread::sleep_for(20ms);
  tb::HardwarePlant plant(cfg);
  ASSERT_TRUE(plant.start(tb::Clock::now() + 5s));
  const double tau[3] = {0.4, -0.3, 0.2};
  const auto end = tb::Clock::now() + 3000ms;
  while (tb::Clock::now() < end) {
    plant.step(tb::Clock::now(), tau);
    std::this_thread::sleep_for(1ms);
  }
  const auto& e = plant.state();
  EXPECT_EQ(plant.status().link, tb::LinkState::kReady);
  EXPECT_EQ(plant.status().fault_bits, 0);
  EXPECT_EQ(e.status, tb::EstimateStatus::kFresh);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(e.q[i], tau[i], 0.06) << i;  // hysteresis 0.03 + fit
  EXPECT_GT(plant.status().duty_frames_sent, 200u);
}
