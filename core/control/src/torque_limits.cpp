#include "teleop/control/torque_limits.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::control {

LimitStatus apply_torque_limits(const TorqueLimits& lim, double dt, bool has_prev, model::VecQ& prev,
                                model::VecQ& tau) noexcept {
  LimitStatus st;
  const bool rate = std::isfinite(lim.rate_max_per_s) && has_prev && prev.size() == tau.size();
  const bool sat = std::isfinite(lim.tau_max);
  for (Eigen::Index j = 0; j < tau.size(); ++j) {
    double t = tau[j];
    if (rate) {
      const double step = lim.rate_max_per_s * dt;
      const double lo = prev[j] - step, hi = prev[j] + step;
      if (t < lo || t > hi) st.rate_limited = true;
      t = std::clamp(t, lo, hi);
    }
    if (sat) {
      if (std::abs(t) > lim.tau_max) st.saturated = true;
      t = std::clamp(t, -lim.tau_max, lim.tau_max);
    }
    tau[j] = t;
  }
  prev = tau;
  return st;
}

}  // namespace teleop::control
