#include "teleop/model/basis_model.hpp"

#include <stdexcept>

namespace teleop::model {

BasisModel::BasisModel(std::string name, int dof, int task_dim, int bodies,
                       std::vector<std::string> names, std::vector<ParamKind> kinds, VecP theta)
    : name_(std::move(name)), dof_(dof), task_(task_dim), bodies_(bodies), names_(std::move(names)),
      kinds_(std::move(kinds)), theta_(std::move(theta)) {
  if (dof_ < 1 || dof_ > kMaxDof) throw std::invalid_argument("model dof out of range 1..36");
  if (task_ < 1 || task_ > kMaxTask) throw std::invalid_argument("model task dimension out of range 1..3");
  if (kinds_.size() != names_.size() || static_cast<int>(kinds_.size()) != theta_.size() ||
      theta_.size() > kMaxParams) {
    throw std::invalid_argument("model parameter names, kinds and values disagree in length");
  }
}

Data BasisModel::make_data() const {
  Data d;
  const int n = dof_, p = num_params();
  d.h = VecX::Zero(task_);
  d.J = MatXQ::Zero(task_, n);
  d.Jdot = MatXQ::Zero(task_, n);
  d.M = MatQ::Zero(n, n);
  d.C = MatQ::Zero(n, n);
  d.G = VecQ::Zero(n);
  d.Kq = VecQ::Zero(n);
  d.B = MatQ::Zero(n, n);
  d.Bqdot = VecQ::Zero(n);
  d.Y = MatQP::Zero(n, p);
  auto s = std::make_unique<BasisScratch>();
  s->M.resize(static_cast<std::size_t>(p));
  s->C.resize(static_cast<std::size_t>(p));
  s->G.resize(static_cast<std::size_t>(p));
  s->Kq.resize(static_cast<std::size_t>(p));
  s->Bd.resize(static_cast<std::size_t>(p));
  for (int j = 0; j < p; ++j) {
    const auto u = static_cast<std::size_t>(j);
    switch (kinds_[u]) {
      case ParamKind::Inertial:
        s->M[u] = MatQ::Zero(n, n);
        s->C[u] = MatQ::Zero(n, n);
        s->G[u] = VecQ::Zero(n);
        break;
      case ParamKind::Stiffness: s->Kq[u] = VecQ::Zero(n); break;
      case ParamKind::Damping: s->Bd[u] = VecQ::Zero(n); break;
    }
  }
  d.scratch = std::move(s);
  return d;
}

void BasisModel::compute_dynamics(Data& d, const VecQ& q, const VecQ& qdot) const {
  eigen_assert(q.size() == dof_ && qdot.size() == dof_);
  auto& s = static_cast<BasisScratch&>(*d.scratch);
  compute_bases(d, s, q, qdot);
  d.M.setZero();
  d.C.setZero();
  d.G.setZero();
  d.Kq.setZero();
  d.B.setZero();
  for (int j = 0; j < num_params(); ++j) {
    const auto u = static_cast<std::size_t>(j);
    const double th = theta_[j];
    switch (kinds_[u]) {
      case ParamKind::Inertial:
        d.M += th * s.M[u];
        d.C += th * s.C[u];
        d.G += th * s.G[u];
        break;
      case ParamKind::Stiffness: d.Kq += th * s.Kq[u]; break;
      case ParamKind::Damping: d.B.diagonal() += th * s.Bd[u]; break;
    }
  }
  d.Bqdot = d.B.diagonal().cwiseProduct(qdot);
}

void BasisModel::compute_regressor(Data& d, const VecQ& q, const VecQ& qdot, const VecQ& v,
                                   const VecQ& a) const {
  eigen_assert(v.size() == dof_ && a.size() == dof_);
  compute_dynamics(d, q, qdot);
  const auto& s = static_cast<const BasisScratch&>(*d.scratch);
  for (int j = 0; j < num_params(); ++j) {
    const auto u = static_cast<std::size_t>(j);
    switch (kinds_[u]) {
      case ParamKind::Inertial:
        d.Y.col(j).noalias() = s.M[u] * a;
        d.Y.col(j).noalias() += s.C[u] * v;
        d.Y.col(j) += s.G[u];
        break;
      case ParamKind::Stiffness: d.Y.col(j) = s.Kq[u]; break;
      case ParamKind::Damping: d.Y.col(j) = s.Bd[u].cwiseProduct(v); break;
    }
  }
}

}  // namespace teleop::model
