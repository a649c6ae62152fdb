#include <gtest/gtest.h>

#include "teleop/input/command_shaper.hpp"

using teleop::input::CommandKind;
using teleop::input::CommandShaper;
using teleop::input::DeviceSample;
using teleop::input::DeviceState;
using teleop::input::ShaperConfig;
using teleop::model::VecX;

namespace {

constexpr double kDt = 0.001;

ShaperConfig config3(CommandKind kind = CommandKind::target) {
  ShaperConfig c;
  c.kind = kind;
  c.task_dim = 3;
  for (int i = 0; i < 3; ++i) c.routes[static_cast<std::size_t>(i)] = {i, 1.0};
  c.engage_bit = 0;
  c.scale = 0.2;
  c.dead_band = 0.1;
  c.rate_max = 0.25;
  c.workspace_min = VecX::Constant(3, -1.0);
  c.workspace_max = VecX::Constant(3, 1.0);
  c.silence_timeout_s = 0.1;
  c.blend_s = 0.2;
  return c;
}

DeviceSample sample(float x, float y, float z, bool engage, bool connected = true) {
  DeviceSample s;
  s.connected = connected;
  s.axes[0] = x;
  s.axes[1] = y;
  s.axes[2] = z;
  s.buttons = engage ? 1u : 0u;
  return s;
}

// A pointing device's sample (the browser): a target position and the dead-man.
DeviceSample at(double x, double y, double z, bool engage) {
  DeviceSample s = sample(0.0f, 0.0f, 0.0f, engage);
  s.position[0] = x;
  s.position[1] = y;
  s.position[2] = z;
  return s;
}

ShaperConfig pointing3() {
  ShaperConfig c = config3();
  c.absolute = true;  // scale and dead band do not apply
  return c;
}

// n ticks, each with the same fresh sample (a device thread faster than the loop).
void run(CommandShaper& sh, const DeviceSample& s, int n) {
  for (int i = 0; i < n; ++i) sh.update(&s, kDt);
}

}  // namespace

TEST(CommandShaper, StartsLostAtTheStartTipUntilASampleArrives) {
  CommandShaper sh(config3(), VecX::Constant(3, 0.1));
  sh.update(nullptr, kDt);
  EXPECT_EQ(sh.state(), DeviceState::lost);
  EXPECT_DOUBLE_EQ(sh.target()[0], 0.1);
  EXPECT_DOUBLE_EQ(sh.hold_weight(), 1.0);
}

TEST(CommandShaper, DeadManReleasedHoldsTheTargetWhateverTheAxes) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(1.0f, -1.0f, 1.0f, false), 500);
  EXPECT_EQ(sh.state(), DeviceState::idle);
  EXPECT_EQ(sh.target(), VecX::Zero(3));
}

TEST(CommandShaper, EngagedTargetMovesAtScaleTimesDeflectionPastTheDeadBand) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);  // armed: button seen released
  // Deflection 0.55 is half-way through the band [0.1, 1]: 0.5 * 0.2 m/s.
  run(sh, sample(0.55f, 0.0f, 0.0f, true), 100);
  EXPECT_EQ(sh.state(), DeviceState::engaged);
  EXPECT_NEAR(sh.target()[0], 100 * kDt * 0.1, 1e-7);
  EXPECT_DOUBLE_EQ(sh.target()[1], 0.0);
}

TEST(CommandShaper, InsideTheDeadBandNothingMoves) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(0.09f, -0.09f, 0.05f, true), 1000);
  EXPECT_EQ(sh.state(), DeviceState::engaged);
  EXPECT_EQ(sh.target(), VecX::Zero(3));
}

TEST(CommandShaper, TargetSpeedNeverExceedsTheRateLimit) {
  ShaperConfig c = config3();
  c.scale = 1.0;  // full deflection on three axes asks sqrt(3) m/s
  CommandShaper sh(c, VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  VecX prev = sh.target();
  for (int i = 0; i < 200; ++i) {
    run(sh, sample(1.0f, 1.0f, 1.0f, true), 1);
    EXPECT_LE((sh.target() - prev).norm(), c.rate_max * kDt + 1e-12);
    prev = sh.target();
  }
  EXPECT_NEAR(sh.target().norm(), 200 * kDt * c.rate_max, 1e-9);
}

TEST(CommandShaper, TargetStaysInsideTheWorkspaceBox) {
  ShaperConfig c = config3();
  c.workspace_max = VecX::Constant(3, 0.05);
  CommandShaper sh(c, VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 2000);  // 0.4 m asked
  EXPECT_DOUBLE_EQ(sh.target()[0], 0.05);
  run(sh, sample(-1.0f, 0.0f, 0.0f, true), 100);  // and it comes back at once, no wind-up
  EXPECT_NEAR(sh.target()[0], 0.05 - 0.02, 1e-9);
}

TEST(CommandShaper, DisconnectHoldsAtOnceAndCountsALoss) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 50);
  const double held = sh.target()[0];
  run(sh, sample(1.0f, 0.0f, 0.0f, true, /*connected=*/false), 1);
  EXPECT_EQ(sh.state(), DeviceState::lost);
  EXPECT_EQ(sh.losses(), 1u);
  run(sh, sample(1.0f, 0.0f, 0.0f, true, false), 100);
  EXPECT_DOUBLE_EQ(sh.target()[0], held);
}

TEST(CommandShaper, SilenceBeyondTheTimeoutIsALossAndNotBefore) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 1);
  for (int i = 0; i < 99; ++i) sh.update(nullptr, kDt);  // 99 ms of silence: last sample still holds
  EXPECT_EQ(sh.state(), DeviceState::engaged);
  sh.update(nullptr, kDt);
  sh.update(nullptr, kDt);  // past 100 ms
  EXPECT_EQ(sh.state(), DeviceState::lost);
}

TEST(CommandShaper, ComingBackWithTheButtonHeldDoesNotEngageUntilReleasedAndPressedAgain) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 50);
  run(sh, sample(0.0f, 0.0f, 0.0f, false, false), 1);  // unplugged
  const double held = sh.target()[0];
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 100);  // back, button (or a stuck one) held
  EXPECT_EQ(sh.state(), DeviceState::idle);
  EXPECT_DOUBLE_EQ(sh.target()[0], held);
  run(sh, sample(1.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 1);
  EXPECT_EQ(sh.state(), DeviceState::engaged);
  EXPECT_EQ(sh.engagements(), 2u);
}

TEST(CommandShaper, ReEngagingContinuesFromTheHeldTargetWithoutAJump) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 100);
  run(sh, sample(1.0f, 0.0f, 0.0f, false), 300);
  const VecX held = sh.target();
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 1);
  EXPECT_LE((sh.target() - held).norm(), 0.25 * kDt + 1e-12);  // one tick at the rate limit at most
}

TEST(CommandShaper, HoldWeightBlendsInAndOutOverBlendTime) {
  CommandShaper sh(config3(), VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(0.0f, 0.0f, 0.0f, true), 100);  // half of blend_s
  EXPECT_NEAR(sh.hold_weight(), 0.5, 1e-9);
  run(sh, sample(0.0f, 0.0f, 0.0f, true), 200);
  EXPECT_DOUBLE_EQ(sh.hold_weight(), 0.0);
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  EXPECT_NEAR(sh.hold_weight(), 0.005, 1e-9);
}

TEST(CommandShaper, ForceCommandSlewsInAndFadesOutAtTheRateLimit) {
  ShaperConfig c = config3(CommandKind::force);
  c.scale = 10.0;     // N at full deflection
  c.rate_max = 20.0;  // N/s
  CommandShaper sh(c, VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 100);
  EXPECT_NEAR(sh.force()[0], 2.0, 1e-9);  // 0.1 s at 20 N/s, not the commanded 10 N
  run(sh, sample(1.0f, 0.0f, 0.0f, true), 1000);
  EXPECT_NEAR(sh.force()[0], 10.0, 1e-9);
  run(sh, sample(1.0f, 0.0f, 0.0f, false), 100);  // dead-man released: fades, no step
  EXPECT_NEAR(sh.force()[0], 8.0, 1e-9);
  EXPECT_EQ(sh.target(), VecX::Zero(3));  // the target is not the force command's
}

TEST(CommandShaper, AxisRouteSignFlipsAndUnroutedAxesStayStill) {
  ShaperConfig c = config3();
  c.routes[0] = {2, -1.0};  // task x <- -device z
  c.routes[1] = {-1, 0.0};  // task y: none
  c.routes[2] = {-1, 0.0};  // task z: none (keeps the rate limit out of this check)
  CommandShaper sh(c, VecX::Zero(3));
  run(sh, sample(0.0f, 0.0f, 0.0f, false), 1);
  run(sh, sample(1.0f, 1.0f, 1.0f, true), 100);
  EXPECT_NEAR(sh.target()[0], -0.02, 1e-9);
  EXPECT_DOUBLE_EQ(sh.target()[1], 0.0);
}

TEST(CommandShaper, ReconnectBetweenTwoTicksIsALossAndNeedsAFreshPress) {
  CommandShaper sh(config3(), VecX::Zero(3));
  DeviceSample s = sample(1.0f, 0.0f, 0.0f, false);
  s.connection = 1;
  run(sh, s, 1);
  s.buttons = 1;
  run(sh, s, 10);
  ASSERT_EQ(sh.state(), DeviceState::engaged);
  s.connection = 2;  // dropped and back before the loop looked: only the newer sample is seen
  run(sh, s, 1);
  EXPECT_EQ(sh.state(), DeviceState::lost);
  EXPECT_EQ(sh.losses(), 1u);
  run(sh, s, 10);
  EXPECT_EQ(sh.state(), DeviceState::idle);  // button held across the loss: not re-armed
}

TEST(PointingShaper, EngagingAnywhereStartsFromTheHeldTargetAndFollowsTheDisplacement) {
  CommandShaper sh(pointing3(), VecX::Constant(3, 0.2));
  run(sh, at(5.0, 5.0, 5.0, false), 10);  // the page's own coordinates: far from the tip
  EXPECT_EQ(sh.state(), DeviceState::idle);
  run(sh, at(5.0, 5.0, 5.0, true), 10);
  EXPECT_EQ(sh.state(), DeviceState::engaged);
  EXPECT_DOUBLE_EQ(sh.target()[0], 0.2) << "engaging is a clutch: no jump to the page's value";
  for (int i = 1; i <= 500; ++i) run(sh, at(5.0 + 1e-4 * i, 5.0, 5.0, true), 1);  // 0.05 m at 0.1 m/s
  run(sh, at(5.05, 5.0, 5.0, true), 200);
  EXPECT_NEAR(sh.target()[0], 0.25, 1e-9);
  EXPECT_DOUBLE_EQ(sh.target()[1], 0.2);
}

TEST(PointingShaper, ReleaseHoldsAndReEngagingElsewhereContinuesFromTheHeldTarget) {
  CommandShaper sh(pointing3(), VecX::Zero(3));
  run(sh, at(0.0, 0.0, 0.0, false), 10);
  run(sh, at(0.0, 0.0, 0.0, true), 1);
  run(sh, at(0.1, 0.0, 0.0, true), 1000);
  const double held = sh.target()[0];
  EXPECT_NEAR(held, 0.1, 1e-9);
  run(sh, at(0.3, 0.0, 0.0, false), 500);  // released: moving the page does nothing
  EXPECT_EQ(sh.state(), DeviceState::idle);
  EXPECT_DOUBLE_EQ(sh.target()[0], held);
  run(sh, at(-3.0, 2.0, 0.0, true), 10);  // pressed again somewhere else
  EXPECT_DOUBLE_EQ(sh.target()[0], held);
  EXPECT_DOUBLE_EQ(sh.target()[1], 0.0);
  run(sh, at(-3.0, 2.05, 0.0, true), 1000);
  EXPECT_NEAR(sh.target()[1], 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(sh.target()[0], held);
}

TEST(PointingShaper, AFastDragIsChasedAtTheRateLimitAndReleasingStopsTheChase) {
  CommandShaper sh(pointing3(), VecX::Zero(3));
  run(sh, at(0.0, 0.0, 0.0, false), 10);
  run(sh, at(0.0, 0.0, 0.0, true), 1);
  run(sh, at(0.5, 0.0, 0.0, true), 1);  // 0.5 m in one tick
  double prev = sh.target()[0];
  EXPECT_NEAR(prev, 0.25 * kDt, 1e-12);
  for (int i = 1; i < 1000; ++i) {
    run(sh, at(0.5, 0.0, 0.0, true), 1);
    EXPECT_LE(sh.target()[0] - prev, 0.25 * kDt + 1e-12);
    prev = sh.target()[0];
  }
  EXPECT_NEAR(prev, 0.25, 1e-6);  // 1 s at 0.25 m/s
  run(sh, at(0.5, 0.0, 0.0, false), 500);
  EXPECT_DOUBLE_EQ(sh.target()[0], prev) << "released before it arrived: held where it was";
}

TEST(PointingShaper, GoalStaysInTheBoxSoDraggingBackMovesAtOnce) {
  CommandShaper sh(pointing3(), VecX::Zero(3));
  run(sh, at(0.0, 0.0, 0.0, false), 10);
  run(sh, at(0.0, 0.0, 0.0, true), 1);
  run(sh, at(3.0, 0.0, 0.0, true), 5000);  // 3 m past the box edge at 1
  EXPECT_DOUBLE_EQ(sh.target()[0], 1.0);
  run(sh, at(2.9, 0.0, 0.0, true), 1000);  // back by 0.1 m: the target leaves the edge by 0.1 m
  EXPECT_NEAR(sh.target()[0], 0.9, 1e-9);
}

TEST(PointingShaper, SilenceIsALossAndComingBackNeedsARelease) {
  CommandShaper sh(pointing3(), VecX::Zero(3));
  run(sh, at(0.0, 0.0, 0.0, false), 10);
  run(sh, at(0.0, 0.0, 0.0, true), 1);
  run(sh, at(0.05, 0.0, 0.0, true), 500);
  for (int i = 0; i < 101; ++i) sh.update(nullptr, kDt);
  EXPECT_EQ(sh.state(), DeviceState::lost);
  EXPECT_EQ(sh.losses(), 1u);
  const double held = sh.target()[0];
  run(sh, at(0.5, 0.0, 0.0, true), 500);  // back, still pressed, moving: nothing until a release
  EXPECT_EQ(sh.state(), DeviceState::idle);
  EXPECT_DOUBLE_EQ(sh.target()[0], held);
}
