// The follower's hardware RobotPort is on the 1 kHz path: measure() (serial + NatNet service,
// configuration estimate, kinematics) and command() must not allocate. Proven against the real
// bytes: the pneumatic-board emulator on a pty and its NatNet stream, as the follower uses them.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "proc.hpp"
#include "teleop/model/presets.hpp"
#include "teleop/node/hardware_port.hpp"
#include "teleop/testing/alloc_counter.hpp"

namespace {

using teleop::test::Proc;
using teleop::test::slurp;

TEST(HardwarePort, MeasureAndCommandAllocateNothingWhileBothLinksRun) {
  const std::string dir = teleop::test::fresh_dir("hwport-alloc");
  const std::string link = dir + "/pneumatic";
  const auto port = static_cast<std::uint16_t>(20000 + (::getpid() + 2500) % 10000);
  Proc emu(
      {TELEOP_PNEUMATIC_EMULATOR, "--link", link, "--segments", "3", "--segment-length", "0.125", "--boot-delay-ms",
       "200", "--natnet", "--natnet-port", std::to_string(port), "--rate", "120", "--duration-s", "30"},
      dir + "/emu.log");
  for (int i = 0; i < 100 && !std::filesystem::exists(link); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(std::filesystem::exists(link)) << slurp(dir + "/emu.log");

  auto model = teleop::model::make_preset("planar3_exp");  // 3 segments = the rig's
  teleop::node::HardwarePortOptions o;
  o.config_file = std::string(TELEOP_SOURCE_DIR) + "/bridge/config/rig_emulated.yaml";
  o.serial = link;
  o.natnet = "127.0.0.1:" + std::to_string(port);
  teleop::node::HardwarePort hw(o, *model);
  std::string why;
  ASSERT_TRUE(hw.start(10.0, why)) << why << "\n" << slurp(dir + "/emu.log");

  teleop::model::VecQ tau = teleop::model::VecQ::Zero(3);
  auto tick = [&](int k) {
    hw.measure(k * 1e-3);
    tau[1] = 0.3 * std::sin(k * 2e-3);  // bends segment 2 back and forth: duties change every frame
    hw.command(tau);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  for (int k = 0; k < 300; ++k) tick(k);  // warm-up: first frames, estimator start
  const auto frames0 = hw.status().duty_frames_sent;
  std::uint64_t allocs = 0;
  {
    teleop::testing::AllocationScope scope;
    for (int k = 300; k < 2300; ++k) tick(k);
    allocs = scope.count();
  }
  EXPECT_EQ(allocs, 0u);
  // The ticks really did I/O: duty frames went out (100 Hz) and the estimate is fresh.
  EXPECT_GT(hw.status().duty_frames_sent - frames0, 100u);
  EXPECT_EQ(hw.failure(), teleop::node::HardwareFailure::kNone);
  EXPECT_FALSE(hw.hold_requested());
  EXPECT_LT(hw.status().mocap_age_s, 0.1);
}

}  // namespace
