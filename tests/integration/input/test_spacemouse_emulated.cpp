// libspnav (the Debian library, unmodified) against the emulated spacenavd: the handshake and
// events cross a real AF_UNIX socket in spacenavd's bytes, and the reader's samples drive the
// simulated leader arm through the device operator. The loop is paced at about 1 kHz only so
// the device thread keeps up; every check is on behaviour (states, targets, directions).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <thread>

#include "teleop/input/device_reader.hpp"
#include "teleop/input/spacemouse_reader.hpp"
#include "teleop/input/spacenavd_emulator.hpp"
#include "teleop/node/robot_port.hpp"
#include "teleop/sim/scenario.hpp"

using namespace teleop;
using input::DeviceState;
using model::VecX;

namespace {

constexpr double kDt = 0.001;
constexpr int kFull = 350;  // the default full_scale

std::string socket_path(const std::string& name) {
  std::filesystem::create_directories(TELEOP_TEST_TMP);
  return std::string(TELEOP_TEST_TMP) + "/" + name + ".sock";
}

// Waits for `pred` up to a generous deadline (a failure, never a timing figure).
bool eventually(const std::function<bool()>& pred, double seconds = 10.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// The simulated leader of spatial_rtsbt.yaml moved by the spacemouse, the law coupled to a
// follower that stays where the leader started.
struct Rig {
  sim::Scenario sc;
  std::unique_ptr<input::DeviceReader> reader;
  input::DeviceOperator* op = nullptr;
  node::SideSetup side;
  control::StateMsg remote;
  double t = 0.0;

  explicit Rig(const std::string& sock) {
    sc = sim::load_scenario(std::string(TELEOP_SOURCE_DIR) + "/sim/scenarios/spatial_rtsbt.yaml", {});
    const VecX X0 = node::simulated_leader_start(sc);
    input::DeviceSetup ds = input::resolve_device(sc.op.input, input::DeviceKind::spacemouse, X0, "test");
    ds.shaper.silence_timeout_s = 2.0;  // host stalls on a loaded VM must not read as silence here
    input::ReaderOptions ro;
    ro.device = sock;
    reader = input::open_device_reader(ds, ro);
    auto o = std::make_unique<input::DeviceOperator>(
        reader->slot(), input::CommandShaper(ds.shaper, X0),
        input::OperatorGains{sc.op.stiffness, sc.op.damping, sc.op.force_max, sc.op.input.hold_damping});
    op = o.get();
    side = node::make_device_leader(sc, std::move(o));
    remote.X = X0;
    remote.Xdot = VecX::Zero(X0.size());
  }
  // One control tick as the node runs it (measure, law, command, advance -> device tick).
  void tick() {
    node::RobotPort& r = *side.robot;
    r.measure(t);
    const control::LawOutput& lo = side.side->step(t, r.q(), r.qdot(), remote, kDt);
    r.command(lo.tau);
    r.advance(t, kDt);
    t += kDt;
    std::this_thread::sleep_for(std::chrono::microseconds(900));
  }
  void ticks(int n) {
    for (int i = 0; i < n; ++i) tick();
  }
  bool tick_until(const std::function<bool()>& pred, int max_ticks = 10000) {
    for (int i = 0; i < max_ticks; ++i) {
      if (pred()) return true;
      tick();
    }
    return pred();
  }
  const input::CommandShaper& shaper() const { return op->shaper(); }
  VecX X() const { return side.robot->X(); }
};

}  // namespace

TEST(SpacemouseOverSpnav, LibspnavCompletesTheV1HandshakeWithTheEmulatedDaemon) {
  input::SpacenavdEmulator emu(socket_path("handshake"));
  input::SpacemouseReader reader(input::ReaderOptions{emu.path(), 10, 50}, kFull);
  ASSERT_TRUE(eventually([&] { return emu.clients() == 1 && reader.connected(); }));
  // spnav_client_name is a v1 request: it arrives only if the protocol change succeeded.
  ASSERT_TRUE(eventually([&] { return emu.last_client_name() == "teleop_leader"; }));
  EXPECT_EQ(reader.connects(), 1u);
}

TEST(SpacemouseOverSpnav, MotionAndButtonsArriveAsSamples) {
  input::SpacenavdEmulator emu(socket_path("samples"));
  input::SpacemouseReader reader(input::ReaderOptions{emu.path(), 10, 50}, kFull);
  ASSERT_TRUE(eventually([&] { return emu.clients() == 1 && emu.last_client_name() == "teleop_leader"; }));
  emu.motion({kFull, -kFull / 2, 0, 0, 0, 7 * kFull});
  emu.button(1, true);
  input::DeviceSample s;
  ASSERT_TRUE(eventually([&] {
    while (reader.slot().take(&s)) {
    }
    return s.events >= 2;
  }));
  EXPECT_TRUE(s.connected);
  EXPECT_FLOAT_EQ(s.axes[0], 1.0f);
  EXPECT_FLOAT_EQ(s.axes[1], -0.5f);
  EXPECT_FLOAT_EQ(s.axes[5], 1.0f);  // clamped at full scale
  EXPECT_EQ(s.buttons, 2u);
  emu.device(false);  // spacenavd up, device unplugged
  ASSERT_TRUE(eventually([&] {
    while (reader.slot().take(&s)) {
    }
    return !s.connected;
  }));
  EXPECT_EQ(s.buttons, 0u);
}

TEST(SpacemouseOverSpnav, APreV1DaemonStillDeliversMotion) {
  input::SpacenavdEmulator emu(socket_path("v0"), /*max_protocol=*/0);
  input::SpacemouseReader reader(input::ReaderOptions{emu.path(), 10, 50}, kFull);
  ASSERT_TRUE(eventually([&] { return reader.connected(); }));
  input::DeviceSample s;
  ASSERT_TRUE(eventually([&] {
    emu.motion({0, 0, kFull, 0, 0, 0});  // resent until the client's v0 fallback is through
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    while (reader.slot().take(&s)) {
    }
    return s.axes[2] == 1.0f;
  }));
  EXPECT_TRUE(emu.last_client_name().empty());  // no v1 requests to an old daemon
}

TEST(SpacemouseOverSpnav, ScriptedMotionDrivesTheLeaderWithDeadManHoldAndReEngage) {
  const std::string sock = socket_path("leader");
  input::SpacenavdEmulator emu(sock);
  Rig rig(sock);
  ASSERT_TRUE(eventually([&] { return emu.clients() == 1 && emu.last_client_name() == "teleop_leader"; }));
  ASSERT_TRUE(rig.tick_until([&] { return rig.shaper().state() == DeviceState::idle; }));
  const VecX X0 = rig.X();
  const VecX target0 = rig.shaper().target();

  // 1. Pushed without the dead-man: nothing moves.
  emu.motion({kFull, 0, 0, 0, 0, 0});
  rig.ticks(300);
  EXPECT_EQ(rig.shaper().state(), DeviceState::idle);
  EXPECT_EQ(rig.shaper().target(), target0);

  // 2. Dead-man held: the target moves +x from the first tick that sees the press.
  emu.button(0, true);
  VecX before = rig.shaper().target();
  ASSERT_TRUE(rig.tick_until([&] {
    if (rig.shaper().state() == DeviceState::engaged) return true;
    before = rig.shaper().target();
    return false;
  }));
  EXPECT_GT(rig.shaper().target()[0], before[0]);  // the same tick, not one later
  rig.ticks(1500);
  const VecX engaged_target = rig.shaper().target();
  EXPECT_GT(engaged_target[0] - target0[0], 0.1);  // ~1.5 s at 0.2 m/s (pacing makes it ~, not =)
  EXPECT_NEAR(engaged_target[1], target0[1], 1e-12);
  EXPECT_GT(rig.X()[0] - X0[0], 0.0);  // the arm follows the operator's pull

  // 3. Dead-man released with the cap still pushed: the target holds exactly.
  emu.button(0, false);
  ASSERT_TRUE(rig.tick_until([&] { return rig.shaper().state() == DeviceState::idle; }));
  const VecX held = rig.shaper().target();
  rig.ticks(300);
  EXPECT_EQ(rig.shaper().target(), held);

  // 4. The daemon drops the connection (restart): lost, target held, full hold damping.
  emu.button(0, true);
  ASSERT_TRUE(rig.tick_until([&] { return rig.shaper().state() == DeviceState::engaged; }));
  emu.drop_clients();
  ASSERT_TRUE(rig.tick_until([&] { return rig.shaper().state() == DeviceState::lost; }));
  const VecX lost_target = rig.shaper().target();
  rig.ticks(400);
  EXPECT_EQ(rig.shaper().target(), lost_target);
  EXPECT_DOUBLE_EQ(rig.shaper().hold_weight(), 1.0);
  EXPECT_GE(rig.shaper().losses(), 1u);

  // 5. It comes back (the reader reconnects): idle until the dead-man is pressed again, then
  //    the target continues from where it was held and the operator's force does not step.
  ASSERT_TRUE(eventually([&] { return emu.clients() == 1; }));
  ASSERT_TRUE(rig.tick_until([&] { return rig.shaper().state() == DeviceState::idle; }));
  EXPECT_EQ(rig.shaper().target(), lost_target);
  emu.motion({kFull, 0, 0, 0, 0, 0});
  emu.button(0, true);
  VecX f_before = rig.side.robot->force();
  VecX target_before = rig.shaper().target();
  ASSERT_TRUE(rig.tick_until([&] {
    if (rig.shaper().state() == DeviceState::engaged) return true;
    f_before = rig.side.robot->force();
    target_before = rig.shaper().target();
    return false;
  }));
  rig.tick();  // the measure of this tick reads the force of the new command
  const double target_step = (rig.shaper().target() - target_before).norm();
  EXPECT_LE(target_step, 2 * 0.25 * kDt + 1e-12);  // at most two ticks at the rate limit
  // F_h = K_P (target - X) - D Xdot: a continuous target keeps it within K_P * that step
  // plus what the arm's own motion changes in two ticks.
  const double f_step = (rig.side.robot->force() - f_before).norm();
  EXPECT_LT(f_step, 1.0) << "operator force stepped by " << f_step << " N on re-engaging";
  EXPECT_EQ(rig.reader->connects(), 2u);
}
