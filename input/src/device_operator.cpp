#include "teleop/input/device_operator.hpp"

#include <algorithm>

namespace teleop::input {

void DeviceOperator::tick(double dt) noexcept {
  const bool fresh = slot_.take(&scratch_);
  if (fresh) ++samples_;
  shaper_.update(fresh ? &scratch_ : nullptr, dt);
}

model::VecX DeviceOperator::force(double /*t*/, const model::VecX& X, const model::VecX& Xdot) const {
  const double d = gains_.damping + shaper_.hold_weight() * gains_.hold_damping;
  model::VecX f = shaper_.config().kind == CommandKind::target
                      ? model::VecX(gains_.stiffness * (shaper_.target() - X) - d * Xdot)
                      : model::VecX(shaper_.force() - d * Xdot);
  for (Eigen::Index i = 0; i < f.size(); ++i) f[i] = std::clamp(f[i], -gains_.force_max, gains_.force_max);
  return f;
}

}  // namespace teleop::input
