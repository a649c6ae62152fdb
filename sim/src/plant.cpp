#include "teleop/sim/plant.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace teleop::sim {

using model::VecQ;
using model::VecX;

Plant::Plant(std::unique_ptr<model::Model> truth, VecQ q0, VecQ qdot0, Integrator integ)
    : model_(std::move(truth)), data_(model_->make_data()), q_(std::move(q0)), qdot_(std::move(qdot0)), integ_(integ) {
  update_kinematics();
}

void Plant::update_kinematics() noexcept {
  model_->compute_kinematics(data_, q_, qdot_);
  X_ = data_.h;
  Xdot_.noalias() = data_.J * qdot_;
}

void Plant::accel(double t, const VecQ& q, const VecQ& qd, const VecQ& tau, const TipForce* f, VecQ& qdd) noexcept {
  model_->compute_dynamics(data_, q, qd);
  // M qdd + (C + B) qd + K q + G = tau + J^T F_tip   (4.18; forces through J^T, SEED_NOTES 2)
  VecQ rhs = tau;
  rhs.noalias() -= data_.C * qd;
  rhs -= data_.Bqdot;
  rhs -= data_.Kq;
  rhs -= data_.G;
  if (f != nullptr) {
    VecX xd;
    xd.noalias() = data_.J * qd;
    const VecX F = f->force(t, data_.h, xd);
    rhs.noalias() += data_.J.transpose() * F;
  }
  Eigen::LDLT<model::MatQ> ldlt(data_.M);
  qdd = ldlt.solve(rhs);
}

void Plant::implicit_damping_step(double t, double h, const VecQ& tau, const TipForce* f) noexcept {
  model_->compute_dynamics(data_, q_, qdot_);
  VecQ rhs = tau;
  rhs -= data_.Kq;
  rhs -= data_.G;
  if (f != nullptr) {
    VecX xd;
    xd.noalias() = data_.J * qdot_;
    const VecX F = f->force(t, data_.h, xd);
    rhs.noalias() += data_.J.transpose() * F;
  }
  VecQ b;
  b.noalias() = data_.M * qdot_;
  b += h * rhs;
  model::MatQ A = data_.M;
  A += h * (data_.C + data_.B);
  Eigen::PartialPivLU<model::MatQ> lu(A);  // C makes A non-symmetric
  qdot_ = lu.solve(b);
  q_ += h * qdot_;
}

void Plant::step(double t, double h, const VecQ& tau, const TipForce* f) noexcept {
  if (integ_ == Integrator::kImplicitDamping) {
    implicit_damping_step(t, h, tau, f);
    return;
  }
  if (integ_ == Integrator::kSemiImplicit) {
    VecQ a;
    accel(t, q_, qdot_, tau, f, a);
    qdot_ += h * a;
    q_ += h * qdot_;
    return;
  }
  VecQ k1v, k2v, k3v, k4v;
  accel(t, q_, qdot_, tau, f, k1v);
  const VecQ q2 = q_ + 0.5 * h * qdot_, v2 = qdot_ + 0.5 * h * k1v;
  accel(t + 0.5 * h, q2, v2, tau, f, k2v);
  const VecQ q3 = q_ + 0.5 * h * v2, v3 = qdot_ + 0.5 * h * k2v;
  accel(t + 0.5 * h, q3, v3, tau, f, k3v);
  const VecQ q4 = q_ + h * v3, v4 = qdot_ + h * k3v;
  accel(t + h, q4, v4, tau, f, k4v);
  q_ += (h / 6.0) * (qdot_ + 2.0 * v2 + 2.0 * v3 + v4);
  qdot_ += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

}  // namespace teleop::sim
