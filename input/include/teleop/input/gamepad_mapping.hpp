// A gamepad's evdev event stream (struct input_event, as read from /dev/input/eventN or
// through libevdev) folded into DeviceSamples: the configured EV_ABS codes into axis slots,
// normalised by their ranges, the configured EV_KEY codes into button bits. Frames commit
// at SYN_REPORT; after SYN_DROPPED everything up to the next SYN_REPORT is discarded.
// Pure, no I/O: the unit tests feed it recorded streams.
#pragma once

#include <linux/input.h>

#include <vector>

#include "teleop/input/device_sample.hpp"

namespace teleop::input {

struct AbsRange {
  int minimum = -32768;
  int maximum = 32767;
};

class GamepadMapping {
 public:
  // ranges[i] is the range of abs_codes[i]; full_scale > 0 overrides the half range.
  GamepadMapping(std::vector<unsigned> abs_codes, std::vector<AbsRange> ranges, std::vector<unsigned> key_codes,
                 double full_scale = 0.0);

  // True when `ev` completed a frame (SYN_REPORT outside a drop): frame() changed.
  bool apply(const input_event& ev) noexcept;
  // The last committed frame (connected is left to the reader).
  [[nodiscard]] const DeviceSample& frame() const noexcept { return frame_; }
  // Device gone: centred axes, every button released.
  void reset() noexcept;

 private:
  std::vector<unsigned> abs_codes_, key_codes_;
  std::vector<double> centre_, half_;
  DeviceSample pending_{}, frame_{};
  bool dropping_ = false;
};

}  // namespace teleop::input
