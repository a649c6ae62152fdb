#include "teleop/sim/environment.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::sim {

model::VecX Disturbance::at(double t, int dim) const {
  model::VecX w = model::VecX::Zero(dim);
  for (const auto& s : terms)
    if (s.axis < dim) w[s.axis] += s.amplitude * std::sin(s.omega_rad_s * t + s.phase_rad);
  return w;
}

Disturbance Disturbance::eq_4_24() {
  Disturbance d;
  auto add = [&](int axis, double a, double w) { d.terms.push_back(SineTerm{axis, a, w, 0.0}); };
  add(0, 0.55, 2), add(0, 0.05, 5), add(0, 0.25, 17), add(0, -0.07, 13), add(0, 0.2, 23);
  add(1, 0.25, 1), add(1, 0.15, 5), add(1, -0.15, 13), add(1, -0.47, 17), add(1, 0.17, 21);
  add(2, 0.1, 21), add(2, -0.05, 11), add(2, 0.35, 19), add(2, -0.4, 3), add(2, 0.12, 17);
  return d;
}

ContactState wall_contact(const std::vector<Wall>& walls, const model::VecX& X, const model::VecX& Xdot) {
  ContactState c;
  c.F_e = model::VecX::Zero(X.size());
  for (const auto& w : walls) {
    const double p = w.normal.dot(X) - w.offset;
    if (p <= 0) continue;
    c.penetration_m = std::max(c.penetration_m, p);
    const double push = std::max(0.0, w.stiffness * p + w.damping * w.normal.dot(Xdot));
    c.F_e += push * w.normal;
  }
  return c;
}

model::VecX FollowerTipForce::force(double t, const model::VecX& X, const model::VecX& Xdot) const {
  model::VecX f = w_.at(t, static_cast<int>(X.size()));
  if (!walls_.empty()) f -= wall_contact(walls_, X, Xdot).F_e;
  return f;
}

}  // namespace teleop::sim
