#include <gtest/gtest.h>

#include "evemu_stream.hpp"
#include "teleop/input/command_shaper.hpp"
#include "teleop/input/gamepad_mapping.hpp"

using teleop::input::AbsRange;
using teleop::input::DeviceSample;
using teleop::input::GamepadMapping;
using teleop::testing::read_evemu;

namespace {

const std::string kData = TELEOP_INPUT_TEST_DATA;

// ABS_X, ABS_Y, ABS_RY into slots 0..2 (the default gamepad map's axes), BTN_TL as bit 0.
GamepadMapping xbox_mapping(const teleop::testing::EvemuStream& s) {
  const std::vector<unsigned> codes = {ABS_X, ABS_Y, ABS_RY};
  std::vector<AbsRange> ranges;
  for (unsigned c : codes) ranges.push_back(s.ranges.at(c));
  return GamepadMapping(codes, ranges, {BTN_TL});
}

// Every committed frame of a stream.
std::vector<DeviceSample> frames(GamepadMapping& m, const std::vector<input_event>& evs) {
  std::vector<DeviceSample> out;
  for (const input_event& ev : evs)
    if (m.apply(ev)) out.push_back(m.frame());
  return out;
}

}  // namespace

TEST(GamepadMapping, RecordedStreamGivesOneFramePerSynReport) {
  const auto s = read_evemu(kData + "/xbox360_engage_push.evemu");
  GamepadMapping m = xbox_mapping(s);
  const auto f = frames(m, s.events);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_EQ(f[0].buttons, 1u);                  // BTN_TL pressed
  EXPECT_NEAR(f[1].axes[0], 0.5, 1e-4);         // ABS_X 16384 of 32767.5
  EXPECT_NEAR(f[1].axes[1], -0.5, 1e-4);        // ABS_Y -16384: stick up (evdev y grows downward)
  EXPECT_NEAR(f[2].axes[0], 1.0, 1e-6);         // ABS_X full right
  EXPECT_FLOAT_EQ(f[2].axes[2], f[1].axes[2]);  // ABS_Z (a trigger) is not mapped: nothing moved
  EXPECT_EQ(f[3].buttons, 1u);                  // value 2 = autorepeat: still held
  EXPECT_EQ(f[4].buttons, 0u);                  // released
  EXPECT_NEAR(f[4].axes[0], 1.0, 1e-6);         // the stick stays where it was
}

TEST(GamepadMapping, EventsApplyOnlyAtTheEndOfTheirFrame) {
  const auto s = read_evemu(kData + "/xbox360_engage_push.evemu");
  GamepadMapping m = xbox_mapping(s);
  for (std::size_t i = 0; i < 3; ++i) (void)m.apply(s.events[i]);  // press, SYN, ABS_X of frame 2
  EXPECT_FLOAT_EQ(m.frame().axes[0], 0.0f);
  EXPECT_EQ(m.frame().buttons, 1u);
}

TEST(GamepadMapping, SynDroppedDiscardsUpToAndIncludingTheNextSynReport) {
  const auto s = read_evemu(kData + "/xbox360_syn_dropped.evemu");
  GamepadMapping m = xbox_mapping(s);
  const auto f = frames(m, s.events);
  ASSERT_EQ(f.size(), 2u);  // the frame broken by the drop is not committed
  EXPECT_NEAR(f[0].axes[0], -1.0, 1e-6);
  EXPECT_NEAR(f[1].axes[0], -1.0, 1e-6);  // ABS_X 0 was before the drop: discarded
  EXPECT_FLOAT_EQ(f[1].axes[1], 0.0f);    // ABS_Y after the drop: discarded
  EXPECT_EQ(f[1].buttons, 0u);            // so is the button press: no engagement from a drop
  EXPECT_NEAR(f[1].axes[2], 1.0, 1e-6);   // the next frame is read again
}

TEST(GamepadMapping, ResetCentresAxesAndReleasesButtons) {
  const auto s = read_evemu(kData + "/xbox360_engage_push.evemu");
  GamepadMapping m = xbox_mapping(s);
  for (std::size_t i = 0; i < 7; ++i) (void)m.apply(s.events[i]);
  ASSERT_EQ(m.frame().buttons, 1u);
  m.reset();
  EXPECT_EQ(m.frame().buttons, 0u);
  EXPECT_FLOAT_EQ(m.frame().axes[0], 0.0f);
}

TEST(GamepadMapping, FullScaleOverridesTheDeviceRange) {
  GamepadMapping m({ABS_X}, {AbsRange{-32768, 32767}}, {BTN_TL}, /*full_scale=*/16000.0);
  (void)m.apply(input_event{{}, EV_ABS, ABS_X, 8000});
  ASSERT_TRUE(m.apply(input_event{{}, EV_SYN, SYN_REPORT, 0}));
  EXPECT_NEAR(m.frame().axes[0], 0.5, 1e-4);
  (void)m.apply(input_event{{}, EV_ABS, ABS_X, 32767});
  ASSERT_TRUE(m.apply(input_event{{}, EV_SYN, SYN_REPORT, 0}));
  EXPECT_FLOAT_EQ(m.frame().axes[0], 1.0f);  // clamped
}

TEST(GamepadMapping, RecordedStreamThroughTheShaperMovesThenHoldsOnRelease) {
  const auto s = read_evemu(kData + "/xbox360_engage_push.evemu");
  GamepadMapping m = xbox_mapping(s);
  teleop::input::ShaperConfig c;
  c.task_dim = 3;
  c.routes = {{{0, 1.0}, {1, -1.0}, {2, -1.0}}};  // the default gamepad map: ABS_X, -ABS_Y, -ABS_RY
  c.workspace_min = teleop::model::VecX::Constant(3, -1.0);
  c.workspace_max = teleop::model::VecX::Constant(3, 1.0);
  teleop::input::CommandShaper sh(c, teleop::model::VecX::Zero(3));
  DeviceSample idle;
  idle.connected = true;
  sh.update(&idle, 0.001);  // armed: button seen released before the stream
  std::vector<double> x_after_frame, y_after_frame;
  for (const input_event& ev : s.events) {
    if (!m.apply(ev)) continue;
    DeviceSample f = m.frame();
    f.connected = true;
    for (int k = 0; k < 4; ++k) sh.update(&f, 0.001);  // 4 ms between the recorded frames
    x_after_frame.push_back(sh.target()[0]);
    y_after_frame.push_back(sh.target()[1]);
  }
  ASSERT_EQ(x_after_frame.size(), 5u);
  EXPECT_DOUBLE_EQ(x_after_frame[0], 0.0);  // engaged, stick centred
  EXPECT_GT(x_after_frame[1], 0.0);         // stick right -> +x
  EXPECT_GT(y_after_frame[1], 0.0);         // stick up -> +y
  EXPECT_GT(x_after_frame[3], x_after_frame[2]);
  EXPECT_DOUBLE_EQ(x_after_frame[4], x_after_frame[3]);  // dead-man let go: held
}
