#include "teleop/control/subtasks.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::control {

using model::MatXQ;
using model::VecQ;
using model::VecX;

namespace {
[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw std::invalid_argument("subtasks." + field + ": " + why);
}
}  // namespace

void validate(const SubtaskParams& p, int dof, int task_dim, int num_bodies) {
  if (p.posture.enabled) {
    if (p.posture.q_rest.size() != dof)
      bad("posture.q_rest",
          "expected " + std::to_string(dof) + " entries, got " + std::to_string(p.posture.q_rest.size()));
    if (p.posture.weights.size() != 0 && p.posture.weights.size() != dof)
      bad("posture.weights", "expected " + std::to_string(dof) + " entries");
    if (p.posture.gain < 0) bad("posture.gain", "must be >= 0");
  }
  if (p.collision.enabled) {
    const auto& c = p.collision;
    if (!(c.r > 0 && c.R > c.r)) bad("collision", "need 0 < r < R");
    if (c.gain < 0) bad("collision.gain", "must be >= 0");
    if (c.inside_margin < 0) bad("collision.inside_margin", "must be >= 0");
    for (const auto& o : c.obstacles)
      if (o.size() != task_dim) bad("collision.obstacles", "each needs " + std::to_string(task_dim) + " coordinates");
    for (const auto& pt : c.points) {
      if (pt.body < 0 || pt.body >= num_bodies)
        bad("collision.points", "body " + std::to_string(pt.body) + " not in [0, " + std::to_string(num_bodies) + ")");
      if (pt.s < 0 || pt.s > 1) bad("collision.points", "s must be in [0, 1]");
    }
  }
  if (p.curvature.enabled) {
    for (const auto& l : p.curvature.limits) {
      if (l.index < 0 || l.index >= dof) bad("curvature.limits", "index " + std::to_string(l.index) + " out of range");
      if (!(l.max > l.min)) bad("curvature.limits", "need max > min");
    }
    if (p.curvature.gain < 0) bad("curvature.gain", "must be >= 0");
  }
  if (!(p.psi_max_norm > 0)) bad("psi_max_norm", "must be > 0");
}

NullSpaceSubtasks::NullSpaceSubtasks(const model::Model& m, SubtaskParams p) : params_(std::move(p)) {
  validate(params_, m.dof(), m.task_dim(), m.num_bodies());
}

double NullSpaceSubtasks::collision_psi(const model::Model& m, const VecQ& q, VecQ& psi) const noexcept {
  return collision_terms(m, q, nullptr, psi, nullptr);
}

double NullSpaceSubtasks::collision_terms(const model::Model& m, const VecQ& q, const VecQ* qdot, VecQ& psi,
                                          VecQ* psi_dot) const noexcept {
  const auto& c = params_.collision;
  const int n = m.dof();
  psi.setZero(n);
  if (psi_dot) psi_dot->setZero(n);
  double dmin = std::numeric_limits<double>::infinity();
  VecX p, pdot;
  MatXQ jp, jpdot;
  const double r2 = c.r * c.r;
  const double big_r2 = c.R * c.R;
  const double big_k = big_r2 - r2;
  const double floor_d = c.r * (1.0 + c.inside_margin);
  const double floor2 = floor_d * floor_d;
  for (const auto& pt : c.points) {
    if (psi_dot) {
      m.body_point_rate(q, *qdot, pt.body, pt.s, p, jp, jpdot);
      pdot.noalias() = jp * (*qdot);
    } else {
      m.body_point(q, pt.body, pt.s, p, jp);
    }
    for (const auto& x0 : c.obstacles) {
      VecX diff = p - x0;
      double d2 = diff.squaredNorm();
      dmin = std::min(dmin, std::sqrt(d2));
      if (d2 >= big_r2) continue;
      VecX diff_dot;
      double d2_dot = 0.0;
      if (psi_dot) {
        diff_dot = pdot;
        d2_dot = 2.0 * diff.dot(pdot);
      }
      if (d2 < floor2) {
        // Keep the direction, evaluate the gradient at the floor distance (d2 then constant).
        const double d = std::sqrt(d2);
        if (d > 1e-12) {
          if (psi_dot) {
            const VecX u = diff / d;
            diff_dot = (floor_d / d) * (pdot - u * u.dot(pdot));
          }
          diff *= floor_d / d;
        }
        d2 = floor2;
        d2_dot = 0.0;
      }
      // (A.4): df/dq = 4 (R^2 - r^2)(d^2 - R^2)/(d^2 - r^2)^3 (X - X0)^T dX/dq
      const double den = d2 - r2;
      const double coef = 4.0 * big_k * (d2 - big_r2) / (den * den * den);
      psi.noalias() -= (c.gain * coef) * (jp.transpose() * diff);
      if (psi_dot) {
        // d coef / d(d^2) = 4 K ((d^2 - r^2) - 3 (d^2 - R^2)) / (d^2 - r^2)^4
        const double dcoef = 4.0 * big_k * (den - 3.0 * (d2 - big_r2)) / (den * den * den * den);
        psi_dot->noalias() -= (c.gain * dcoef * d2_dot) * (jp.transpose() * diff);
        psi_dot->noalias() -= (c.gain * coef) * (jpdot.transpose() * diff);
        psi_dot->noalias() -= (c.gain * coef) * (jp.transpose() * diff_dot);
      }
    }
  }
  return dmin;
}

SubtaskStatus NullSpaceSubtasks::evaluate(const model::Model& m, const VecQ& q, const VecQ& qdot, VecQ& psi,
                                          VecQ& psi_dot) const noexcept {
  const int n = m.dof();
  SubtaskStatus st;
  psi.setZero(n);
  psi_dot.setZero(n);
  if (params_.posture.enabled) {
    const auto& t = params_.posture;
    if (t.weights.size() == n) {
      psi.array() -= t.gain * t.weights.array() * (q - t.q_rest).array();
      psi_dot.array() -= t.gain * t.weights.array() * qdot.array();
    } else {
      psi -= t.gain * (q - t.q_rest);
      psi_dot -= t.gain * qdot;
    }
  }
  if (params_.curvature.enabled && !params_.curvature.limits.empty()) {
    const auto& t = params_.curvature;
    // f = prod g_j, grad_j f = f h_j, Hess = f (h h^T + diag(h')).
    double f = 1.0;
    VecQ h = VecQ::Zero(n);
    VecQ hp = VecQ::Zero(n);
    for (const auto& l : t.limits) {
      const double lo = l.min + t.margin, hi = l.max - t.margin;
      const double qj = std::clamp(q[l.index], lo, hi);
      const double a = l.max - qj, b = qj - l.min;
      f *= 1.0 / (a * b);
      h[l.index] += 1.0 / a - 1.0 / b;
      hp[l.index] += 1.0 / (a * a) + 1.0 / (b * b);
    }
    const double hq = h.dot(qdot);
    psi.noalias() -= (t.gain * f) * h;
    psi_dot.noalias() -= (t.gain * f * hq) * h;
    psi_dot.array() -= t.gain * f * hp.array() * qdot.array();
  }
  if (params_.collision.enabled) {
    VecQ pc, pcd;
    st.min_obstacle_distance = collision_terms(m, q, &qdot, pc, &pcd);
    psi += pc;
    psi_dot += pcd;
  }
  const double pn = psi.norm();
  if (pn > params_.psi_max_norm) {
    // psi_sat = c psi with c = max/||psi||: d/dt = c (psidot - psi (psi . psidot)/||psi||^2).
    const double c = params_.psi_max_norm / pn;
    const double proj = psi.dot(psi_dot) / (pn * pn);
    psi_dot = c * (psi_dot - proj * psi);
    psi *= c;
    st.psi_saturated = true;
  }
  return st;
}

}  // namespace teleop::control
