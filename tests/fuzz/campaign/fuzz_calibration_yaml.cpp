// libFuzzer target: a torque -> PWM calibration file (bridge/config/calibration_*.yaml,
// written by teleop_calibrate) through load_calibration, then the map built from it
// (TorqueToPwm) as the hardware plant uses it every tick. Contract: a calibration, or
// std::runtime_error naming the file (never a yaml-cpp exception); a calibration that loads
// gives, for every torque, a finite duty in [-1, 1] of the torque's sign, and finite torques back.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "teleop/bridge/torque_map.hpp"

namespace br = teleop::bridge;
using teleop::fuzz::finding;

TELEOP_FUZZ_YAML_MUTATOR()

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = teleop::fuzz::write_file("calibration.yaml", data, size);
  br::Calibration c;
  if (!teleop::fuzz::expect_error<std::runtime_error>(path, [&] { c = br::load_calibration(path); })) return 0;
  const br::TorqueToPwm map(c);
  for (int s = 0; s < map.segments(); ++s) {
    const double ma = map.max_torque(s, true), mb = map.max_torque(s, false);
    if (!std::isfinite(ma) || !std::isfinite(mb))
      finding("segments[" + std::to_string(s) + "]: non-finite max torque accepted");
    for (double tau : {0.0, 1e-9, 0.5 * ma, ma, 2 * ma, -0.5 * mb, -mb, -2 * mb, 1e300, -1e300, c.torque_deadband,
                       -c.torque_deadband * 1.5}) {
      const double d = map.duty(s, tau);
      if (!std::isfinite(d) || d < -1.0 || d > 1.0)
        finding("segments[" + std::to_string(s) + "]: duty " + std::to_string(d) + " for torque " +
                std::to_string(tau));
      if ((tau > 0 && d < 0) || (tau < 0 && d > 0))
        finding("segments[" + std::to_string(s) + "]: duty of the wrong sign for torque " + std::to_string(tau));
      const double back = map.torque(s, d);
      if (!std::isfinite(back))
        finding("segments[" + std::to_string(s) + "]: non-finite torque for duty " + std::to_string(d));
    }
  }
  return 0;
}
