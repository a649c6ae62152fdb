#include "teleop/sim/operator.hpp"

#include <algorithm>

namespace teleop::sim {

const Phase* Operator::active(double t) const noexcept {
  for (const auto& ph : p_.schedule)
    if (ph.target && t >= ph.start_s && t < ph.end_s) return &ph;
  return nullptr;
}

model::VecX Operator::force(double t, const model::VecX& X, const model::VecX& Xdot) const {
  model::VecX f = model::VecX::Zero(X.size());
  const Phase* ph = active(t);
  if (ph == nullptr) return f;
  f = p_.stiffness * (*ph->target - X) - p_.damping * Xdot;
  for (Eigen::Index i = 0; i < f.size(); ++i) f[i] = std::clamp(f[i], -p_.force_max, p_.force_max);
  return f;
}

std::vector<Phase> full_schedule(const std::vector<Phase>& forced, double duration_s) {
  std::vector<Phase> sorted = forced;
  std::sort(sorted.begin(), sorted.end(), [](const Phase& a, const Phase& b) { return a.start_s < b.start_s; });
  std::vector<Phase> out;
  double t = 0.0;
  for (auto ph : sorted) {
    if (!ph.target || ph.start_s >= duration_s) continue;
    ph.end_s = std::min(ph.end_s, duration_s);
    if (ph.start_s > t + 1e-12) out.push_back(Phase{t, ph.start_s, std::nullopt});
    out.push_back(ph);
    t = ph.end_s;
  }
  if (t < duration_s - 1e-12) out.push_back(Phase{t, duration_s, std::nullopt});
  return out;
}

}  // namespace teleop::sim
