// The follower's plant when it is real hardware (or its emulators): torques go out through
// the torque->PWM map and the pneumatic link, the configuration comes back from NatNet
// through the estimator. One object for the follower to own; step() is called from the
// control loop and never blocks, allocates or throws. Config: one YAML file (see
// docs/bridge.md), parsed at start-up with file/field errors.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "teleop/bridge/configuration_estimator.hpp"
#include "teleop/bridge/natnet_client.hpp"
#include "teleop/bridge/pneumatic_link.hpp"
#include "teleop/bridge/torque_map.hpp"

namespace teleop::bridge {

struct HardwarePlantConfig {
  PneumaticConfig serial;
  NatNetConfig natnet;
  Calibration calibration;
  std::variant<PlanarEstimatorConfig, SpatialEstimatorConfig> estimator;
  // Spatial rigs configured by name (estimator.rigid_body_names): resolved to ids from Motive's
  // model definitions in start(). Empty: the ids of the estimator config are used as given.
  std::vector<std::string> rigid_body_names;
  EstimatorTiming timing;
  double command_rate_hz{100.0};  // the PWM period is 10 ms: faster only loads the line
};

// Throws std::runtime_error "<file>: <field>: <reason>". The calibration path inside is
// resolved relative to the config file.
[[nodiscard]] HardwarePlantConfig load_hardware_config(const std::string& path);

struct HardwareStatus {
  LinkState link{LinkState::kDisconnected};
  std::uint16_t fault_bits{0};
  double telemetry_age_s{-1};  // since the last TELEMETRY (-1: none yet); > ~0.05 s means trouble
  EstimateStatus mocap{EstimateStatus::kNone};
  double mocap_age_s{0};
  double mocap_latency_s{0};  // exposure -> receive, last frame
  std::uint32_t duty_frames_sent{0};
};

class HardwarePlant {
 public:
  explicit HardwarePlant(HardwarePlantConfig cfg);

  // Opens both links and waits for the board (start-up; throws on socket errors, returns
  // false if the board did not become ready before the deadline). With rigid bodies named, or a
  // NatNet bitstream requested, it first connects to Motive (SERVERINFO, "Bitstream,M.m",
  // MODELDEF) and throws std::runtime_error naming the name or version that failed.
  [[nodiscard]] bool start(Clock::time_point deadline);

  // One control tick: services both links, refreshes the estimate, and (at command_rate_hz)
  // sends the duties for tau (one torque per segment; sign selects the compartment).
  void step(Clock::time_point now, std::span<const double> tau) noexcept;

  [[nodiscard]] const ConfigurationEstimate& state() const noexcept { return estimate_; }
  [[nodiscard]] const HardwareStatus& status() const noexcept { return status_; }
  [[nodiscard]] int segments() const noexcept { return map_.segments(); }
  [[nodiscard]] PneumaticLink& link() noexcept { return link_; }
  [[nodiscard]] NatNetClient& mocap() noexcept { return *mocap_; }

 private:
  HardwarePlantConfig cfg_;
  TorqueToPwm map_;
  PneumaticLink link_;
  std::unique_ptr<NatNetClient> mocap_;  // 64 KiB receive buffer: keep it off the stack
  ConfigurationEstimator estimator_;
  ConfigurationEstimate estimate_;
  HardwareStatus status_;
  std::unique_ptr<StampedFrame> frame_;
  Clock::time_point next_command_{};
  std::array<double, TPU_MAX_SEGMENTS> duty_{};
};

}  // namespace teleop::bridge
