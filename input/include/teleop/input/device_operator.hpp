// The operator a person drives through a device (teleop_leader --input): the scripted
// spring-damper of sim::Operator pulled to the device's target instead of the schedule's, or
// the device's force on the tip, with hold damping while disengaged or lost.
#pragma once

#include "teleop/input/command_shaper.hpp"
#include "teleop/input/device_sample.hpp"
#include "teleop/runtime/latest_slot.hpp"
#include "teleop/sim/plant.hpp"

namespace teleop::input {

struct OperatorGains {
  double stiffness = 0.0;     // K_P, N/m (target command)
  double damping = 0.0;       // K_D, Ns/m
  double force_max = 1e9;     // |F_h,i|, N
  double hold_damping = 0.0;  // Ns/m added in proportion to the shaper's hold weight
};

class DeviceOperator final : public sim::TipForce {
 public:
  // `slot` is written by the device thread and must outlive this.
  DeviceOperator(runtime::LatestSlot<DeviceSample>& slot, CommandShaper shaper, OperatorGains gains)
      : slot_(slot), shaper_(std::move(shaper)), gains_(gains) {}

  // Once per control tick, in the loop: the newest sample, if any, through the shaper.
  void tick(double dt) noexcept;
  // F_h of the current command at the tip state (X, Xdot); pure, so plant sub-steps may call it.
  [[nodiscard]] model::VecX force(double t, const model::VecX& X, const model::VecX& Xdot) const override;
  [[nodiscard]] const CommandShaper& shaper() const noexcept { return shaper_; }
  [[nodiscard]] std::uint64_t samples() const noexcept { return samples_; }

 private:
  runtime::LatestSlot<DeviceSample>& slot_;
  CommandShaper shaper_;
  OperatorGains gains_;
  DeviceSample scratch_{};
  std::uint64_t samples_ = 0;
};

}  // namespace teleop::input
