// A 3-D mouse through spacenavd and libspnav's AF_UNIX protocol: motion (x y z rx ry rz)
// and buttons into DeviceSamples; spacenavd gone, or its device removed, is a disconnect;
// reconnects every retry_ms. libspnav keeps one connection per process, so one reader at a time.
#pragma once

#include "teleop/input/device_reader.hpp"

namespace teleop::input {

class SpacemouseReader final : public DeviceReader {
 public:
  // o.device non-empty: that socket (through libspnav's SPNAV_SOCKET); else libspnav's search
  // (SPNAV_SOCKET, `socket = ` in /etc/spnavrc, /var/run/spnav.sock).
  SpacemouseReader(ReaderOptions o, double full_scale);
  ~SpacemouseReader() override;
  [[nodiscard]] const char* kind() const noexcept override { return "spacemouse"; }

 private:
  void run() override;
  double full_scale_;
};

}  // namespace teleop::input
