// Test-only model: planar N-link arm with point masses at the link ends, joint springs
// k and dampers b (so it is elastic like the soft follower), optional gravity along -y.
// Theta = [m_1 .. m_N, k, b]; C = sum_k m_k J_k^T Jdot_k (Christoffel-consistent for point
// masses, Mdot - 2C skew). Small enough to check the control laws against by hand.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "teleop/model/model.hpp"

namespace teleop::testing {

class PlanarArm final : public model::Model {
 public:
  PlanarArm(std::vector<double> lengths, std::vector<double> masses, double k, double b, double g = 0.0)
      : L_(std::move(lengths)), m_(std::move(masses)), k_(k), b_(b), g_(g) {
    for (std::size_t i = 0; i < L_.size(); ++i) names_.push_back("m" + std::to_string(i + 1));
    names_.push_back("k");
    names_.push_back("b");
  }

  std::string_view name() const override { return "planar_arm"; }
  int dof() const override { return static_cast<int>(L_.size()); }
  int task_dim() const override { return 2; }
  int num_bodies() const override { return dof(); }
  int num_params() const override { return dof() + 2; }
  std::span<const std::string> param_names() const override { return names_; }
  model::VecP params() const override {
    model::VecP p(num_params());
    for (int i = 0; i < dof(); ++i) p[i] = m_[i];
    p[dof()] = k_;
    p[dof() + 1] = b_;
    return p;
  }
  std::unique_ptr<model::Model> with_params(const model::VecP& t) const override {
    std::vector<double> m(t.data(), t.data() + dof());
    return std::make_unique<PlanarArm>(L_, m, t[dof()], t[dof() + 1], g_);
  }
  model::Data make_data() const override {
    model::Data d;
    const int n = dof();
    d.h.setZero(2);
    d.J.setZero(2, n);
    d.Jdot.setZero(2, n);
    d.M.setZero(n, n);
    d.C.setZero(n, n);
    d.G.setZero(n);
    d.Kq.setZero(n);
    d.B.setZero(n, n);
    d.Bqdot.setZero(n);
    d.Y.setZero(n, num_params());
    return d;
  }

  // Position, Jacobian and its time derivative of the end of link i (0-based) scaled by s.
  void point(const model::VecQ& q, const model::VecQ& qd, int body, double s, model::VecX& p, model::MatXQ& jp,
             model::MatXQ* jpd) const {
    const int n = dof();
    p.setZero(2);
    jp.setZero(2, n);
    if (jpd) jpd->setZero(2, n);
    double phi = 0.0, phid = 0.0;
    for (int j = 0; j <= body; ++j) {
      phi += q[j];
      phid += qd.size() ? qd[j] : 0.0;
      const double l = (j == body) ? s * L_[j] : L_[j];
      p[0] += l * std::cos(phi);
      p[1] += l * std::sin(phi);
      for (int c = 0; c <= j; ++c) {
        jp(0, c) += -l * std::sin(phi);
        jp(1, c) += l * std::cos(phi);
        if (jpd) {
          (*jpd)(0, c) += -l * std::cos(phi) * phid;
          (*jpd)(1, c) += -l * std::sin(phi) * phid;
        }
      }
    }
  }

  void compute_kinematics(model::Data& d, const model::VecQ& q, const model::VecQ& qd) const override {
    point(q, qd, dof() - 1, 1.0, d.h, d.J, &d.Jdot);
  }
  void compute_dynamics(model::Data& d, const model::VecQ& q, const model::VecQ& qd) const override {
    compute_kinematics(d, q, qd);
    const int n = dof();
    d.M.setZero(n, n);
    d.C.setZero(n, n);
    d.G.setZero(n);
    model::VecX p;
    model::MatXQ jk, jkd;
    for (int k = 0; k < n; ++k) {
      point(q, qd, k, 1.0, p, jk, &jkd);
      d.M.noalias() += m_[k] * jk.transpose() * jk;
      d.C.noalias() += m_[k] * jk.transpose() * jkd;
      d.G.noalias() += (m_[k] * g_) * jk.row(1).transpose();
    }
    d.Kq = k_ * q;
    d.B = b_ * model::MatQ::Identity(n, n);
    d.Bqdot = b_ * qd;
  }
  void compute_regressor(model::Data& d, const model::VecQ& q, const model::VecQ& qd, const model::VecQ& v,
                         const model::VecQ& a) const override {
    const int n = dof();
    d.Y.setZero(n, num_params());
    model::VecX p;
    model::MatXQ jk, jkd;
    for (int k = 0; k < n; ++k) {
      point(q, qd, k, 1.0, p, jk, &jkd);
      model::VecX acc = jk * a + jkd * v;
      acc[1] += g_;
      d.Y.col(k).noalias() = jk.transpose() * acc;
    }
    d.Y.col(n) = q;
    d.Y.col(n + 1) = v;
  }
  void body_point(const model::VecQ& q, int body, double s, model::VecX& p, model::MatXQ& jp) const override {
    point(q, model::VecQ(), body, s, p, jp, nullptr);
  }

 private:
  std::vector<double> L_, m_;
  double k_, b_, g_;
  std::vector<std::string> names_;
};

}  // namespace teleop::testing
