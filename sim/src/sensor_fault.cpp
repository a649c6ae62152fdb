#include "teleop/sim/sensor_fault.hpp"

namespace teleop::sim {

SensorFault::SensorFault(const SensorFaultParams& p, int dof)
    : p_(p), bias_(model::VecQ::Zero(dof)), held_q_(model::VecQ::Zero(dof)) {
  for (int i = 0; i < dof && i < static_cast<int>(p.bias.size()); ++i) bias_[i] = p.bias[static_cast<std::size_t>(i)];
}

void SensorFault::apply(double t, model::VecQ& q, model::VecQ& qdot) noexcept {
  if (!p_.bias.empty() && t >= p_.bias_at_s) q += bias_;
  const bool frozen = t >= p_.freeze_at_s && t < p_.freeze_at_s + p_.freeze_for_s;
  if (frozen && !holding_) held_q_ = q;  // the last value the sensor delivered
  holding_ = frozen;
  if (frozen) {
    q = held_q_;
    qdot.setZero();
  }
}

}  // namespace teleop::sim
