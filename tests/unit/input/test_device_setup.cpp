#include <gtest/gtest.h>
#include <linux/input.h>

#include "teleop/input/device_setup.hpp"
#include "teleop/sim/scenario.hpp"

using teleop::input::DeviceKind;
using teleop::input::resolve_device;
using teleop::model::VecX;

TEST(DeviceSetup, DefaultSpacemouseMapResolvesToLibspnavSlots) {
  const teleop::sim::InputSpec spec;  // axes x, -z, y; button 0
  const auto d = resolve_device(spec, DeviceKind::spacemouse, VecX::Zero(3), "f.yaml: operator.input");
  EXPECT_EQ(d.shaper.routes[0].slot, 0);
  EXPECT_EQ(d.shaper.routes[1].slot, 2);
  EXPECT_DOUBLE_EQ(d.shaper.routes[1].sign, -1.0);
  EXPECT_EQ(d.shaper.routes[2].slot, 1);
  EXPECT_EQ(d.shaper.engage_bit, 0);
  EXPECT_DOUBLE_EQ(d.shaper.workspace_max[0], 0.5);  // start tip + workspace_half_m
}

TEST(DeviceSetup, GamepadNamesResolveThroughLibevdev) {
  const teleop::sim::InputSpec spec;  // ABS_X, -ABS_Y, -ABS_RY; BTN_TL
  const auto d = resolve_device(spec, DeviceKind::gamepad, VecX::Zero(3), "f.yaml: operator.input");
  ASSERT_EQ(d.abs_codes.size(), 3u);
  EXPECT_EQ(d.abs_codes[1], static_cast<unsigned>(ABS_Y));
  EXPECT_EQ(d.abs_codes[2], static_cast<unsigned>(ABS_RY));
  ASSERT_EQ(d.key_codes.size(), 1u);
  EXPECT_EQ(d.key_codes[0], static_cast<unsigned>(BTN_TL));
}

TEST(DeviceSetup, PlanarTaskUsesTheFirstTwoAxes) {
  const teleop::sim::InputSpec spec;
  const auto d = resolve_device(spec, DeviceKind::spacemouse, VecX::Zero(2), "f.yaml: operator.input");
  EXPECT_EQ(d.shaper.task_dim, 2);
}

TEST(DeviceSetup, ErrorsNameTheFileTheFieldAndTheReason) {
  teleop::sim::InputSpec spec;
  spec.gamepad.axes = {"ABS_X", "ABS_NOPE", "ABS_Y"};
  try {
    (void)resolve_device(spec, DeviceKind::gamepad, VecX::Zero(3), "f.yaml: operator.input");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("f.yaml: operator.input.gamepad.axes: unknown axis 'ABS_NOPE'"),
              std::string::npos)
        << e.what();
  }
  spec = {};
  spec.spacemouse.engage_button = "left";
  EXPECT_THROW((void)resolve_device(spec, DeviceKind::spacemouse, VecX::Zero(3), "w"), std::invalid_argument);
  spec = {};
  spec.workspace_min = {0.0, 0.0};
  spec.workspace_max = {1.0, 1.0};
  EXPECT_THROW((void)resolve_device(spec, DeviceKind::spacemouse, VecX::Zero(3), "w"), std::invalid_argument);
}

TEST(DeviceSetup, ScenarioOperatorInputBlockParsesAndRejectsUnknownKeys) {
  const std::string file = std::string(TELEOP_SOURCE_DIR) + "/sim/scenarios/spatial_rtsbt.yaml";
  const auto sc = teleop::sim::load_scenario(
      file, {"operator.input.command=force", "operator.input.scale=4", "operator.input.spacemouse.engage_button='1'",
             "operator.input.gamepad.axes=[ABS_RX, ABS_RY, none]"});
  EXPECT_EQ(sc.op.input.command, "force");
  EXPECT_DOUBLE_EQ(sc.op.input.scale, 4.0);
  EXPECT_EQ(sc.op.input.spacemouse.engage_button, "1");
  EXPECT_EQ(sc.op.input.spacemouse.axes.size(), 3u);  // the default kept
  EXPECT_EQ(sc.op.input.gamepad.axes[2], "none");
  const auto d = resolve_device(sc.op.input, DeviceKind::spacemouse, VecX::Zero(3), "w");
  EXPECT_EQ(d.shaper.kind, teleop::input::CommandKind::force);
  EXPECT_EQ(d.shaper.engage_bit, 1);
  try {
    (void)teleop::sim::load_scenario(file, {"operator.input.dead_man=1"});
    FAIL() << "unknown key accepted";
  } catch (const teleop::sim::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("operator.input.dead_man"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)teleop::sim::load_scenario(file, {"operator.input.command=position"}), teleop::sim::ScenarioError);
}
