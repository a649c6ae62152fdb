// What a device thread hands to the 1 kHz loop: the device's whole state at one instant,
// normalised (axes in [-1, 1], buttons as bits), plain data for runtime::LatestSlot.
#pragma once

#include <cstdint>

namespace teleop::input {

inline constexpr int kMaxAxes = 8;
inline constexpr int kMaxPosition = 3;  // model::kMaxTask

struct DeviceSample {
  std::uint64_t seq = 0;               // counts every publish, heartbeats included
  std::int64_t stamp_ns = 0;           // CLOCK_MONOTONIC when the device thread published it
  bool connected = false;              // false: the device or its daemon is gone (hold at once)
  std::uint32_t connection = 0;        // counts connections: a change means it was lost in between
  float axes[kMaxAxes] = {};           // deflection, full scale = +-1
  std::uint32_t buttons = 0;           // bit i: button slot i held
  std::uint64_t events = 0;            // device events folded in so far (motion, button, input_event)
  double position[kMaxPosition] = {};  // a pointing device's target (m, task frame): ShaperConfig::absolute
};

}  // namespace teleop::input
