// From the scenario's `operator.input` block (sim::InputSpec) to what a device thread and the
// shaper need: axis names resolved to sample slots, the engage button to a bit, the box.
// Start-up only; throws std::invalid_argument naming the field.
#pragma once

#include <string>
#include <vector>

#include "teleop/input/command_shaper.hpp"
#include "teleop/sim/operator.hpp"

namespace teleop::input {

// browser: the dashboard's page over DDS (rt/teleop/operator/command), a target position.
enum class DeviceKind { spacemouse, gamepad, browser };

struct DeviceSetup {
  DeviceKind kind = DeviceKind::spacemouse;
  ShaperConfig shaper;
  double full_scale = 0.0;          // raw reading at full deflection (0: the device's own range)
  std::vector<unsigned> abs_codes;  // gamepad: EV_ABS code read into sample slot i
  std::vector<unsigned> key_codes;  // gamepad: EV_KEY code read into button bit i
};

// The spacemouse's sample slots, in libspnav's motion order.
inline constexpr const char* kSpacemouseAxes[6] = {"x", "y", "z", "rx", "ry", "rz"};

// `where` prefixes errors ("FILE: operator.input").
[[nodiscard]] DeviceSetup resolve_device(const sim::InputSpec& spec, DeviceKind kind, const model::VecX& X0,
                                         const std::string& where);

}  // namespace teleop::input
