// A gamepad or joystick through libevdev on /dev/input/eventN: the thin reader around
// GamepadMapping (ranges from the device's absinfo, SYN_DROPPED resynced by libevdev).
// A vanished node (ENODEV) is a disconnect; reopened every retry_ms.
#pragma once

#include "teleop/input/device_reader.hpp"

namespace teleop::input {

class GamepadReader final : public DeviceReader {
 public:
  GamepadReader(ReaderOptions o, DeviceSetup setup);
  ~GamepadReader() override;
  [[nodiscard]] const char* kind() const noexcept override { return "gamepad"; }

 private:
  void run() override;
  DeviceSetup setup_;
};

}  // namespace teleop::input
