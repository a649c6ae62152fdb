// The safety layer between a person's device and the leader (docs/input.md): dead band, axis
// map and scale, the dead-man (engage button held), rate and workspace limits, and the hold
// on disconnect or silence. Pure and real-time: update() never allocates, locks or throws.
#pragma once

#include <array>
#include <cstdint>

#include "teleop/input/device_sample.hpp"
#include "teleop/model/types.hpp"

namespace teleop::input {

enum class CommandKind : std::uint8_t { target, force };
// idle: connected, dead-man released; engaged: the device moves the command; lost: the
// device is disconnected or its thread silent beyond the timeout.
enum class DeviceState : std::uint8_t { idle, engaged, lost };
[[nodiscard]] const char* to_string(DeviceState s) noexcept;

// One task axis: which sample axis drives it and with what sign (0: none).
struct AxisRoute {
  int slot = -1;
  double sign = 0.0;
};

struct ShaperConfig {
  CommandKind kind = CommandKind::target;
  int task_dim = 3;
  std::array<AxisRoute, model::kMaxTask> routes{};
  int engage_bit = 0;  // the dead-man button's bit in DeviceSample::buttons
  double scale = 0.2;  // m/s or N at full deflection
  double dead_band = 0.1;
  double rate_max = 0.25;                    // m/s (target) or N/s (force)
  model::VecX workspace_min, workspace_max;  // target box
  double silence_timeout_s = 0.1;
  double blend_s = 0.2;
  // A pointing device (the browser) sends a target position, not a deflection: while engaged,
  // the target follows the position's displacement since the engage (a clutch), at rate_max.
  bool absolute = false;
};

class CommandShaper {
 public:
  // Sizes everything (start-up only). X0: the tip where the session starts (the first target).
  CommandShaper(const ShaperConfig& cfg, const model::VecX& X0);

  // One control tick of dt with the newest sample if one arrived since the last tick.
  void update(const DeviceSample* fresh, double dt) noexcept;

  [[nodiscard]] DeviceState state() const noexcept { return state_; }
  // The commanded target (target kind) or force (force kind), after every limit.
  [[nodiscard]] const model::VecX& target() const noexcept { return target_; }
  [[nodiscard]] const model::VecX& force() const noexcept { return force_; }
  // 0 while engaged, 1 once disengaged or lost for blend_s: how much hold damping applies.
  [[nodiscard]] double hold_weight() const noexcept { return hold_weight_; }
  [[nodiscard]] const ShaperConfig& config() const noexcept { return cfg_; }
  [[nodiscard]] std::uint64_t losses() const noexcept { return losses_; }
  [[nodiscard]] std::uint64_t engagements() const noexcept { return engagements_; }
  [[nodiscard]] double engaged_s() const noexcept { return engaged_s_; }
  [[nodiscard]] double silence_s() const noexcept { return silence_s_; }

 private:
  [[nodiscard]] double deflection(int task_axis) const noexcept;
  void follow_position(const DeviceSample* fresh, bool was_engaged, double dt) noexcept;

  ShaperConfig cfg_;
  DeviceSample last_{};
  bool have_sample_ = false;
  bool armed_ = false;  // the engage button was seen released since the last loss
  DeviceState state_ = DeviceState::lost;
  model::VecX target_, force_, rate_;
  model::VecX goal_;  // absolute: where the position's displacement asks the target to be
  double hold_weight_ = 1.0;
  double silence_s_ = 0.0;
  double engaged_s_ = 0.0;
  std::uint64_t losses_ = 0, engagements_ = 0;
};

}  // namespace teleop::input
