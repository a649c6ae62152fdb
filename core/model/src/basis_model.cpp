#include "teleop/model/basis_model.hpp"

#include <array>
#include <cstring>
#include <stdexcept>
#include <typeinfo>

namespace teleop::model {

BasisModel::BasisModel(std::string name, int dof, int task_dim, int bodies, std::vector<std::string> names,
                       std::vector<ParamKind> kinds, VecP theta)
    : name_(std::move(name)),
      dof_(dof),
      task_(task_dim),
      bodies_(bodies),
      names_(std::move(names)),
      kinds_(std::move(kinds)),
      theta_(std::move(theta)) {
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
      case ParamKind::Stiffness:
        s->Kq[u] = VecQ::Zero(n);
        break;
      case ParamKind::Damping:
        s->Bd[u] = VecQ::Zero(n);
        break;
    }
  }
  d.scratch = std::move(s);
  return d;
}

namespace {

bool same_state(const VecQ& a, const VecQ& b) noexcept {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(double)) == 0;
}

// c += th * a over the leading n x n block, which is contiguous (column stride n): plain
// loops, since at these sizes Eigen's dynamic-size expression set-up costs more than the
// arithmetic. Element by element this is the same operation as c += th * a.
void add_scaled(double* c, double th, const double* a, int count) noexcept {
  for (int k = 0; k < count; ++k) c[k] += th * a[k];
}

void set_zero(double* c, int count) noexcept {
  for (int k = 0; k < count; ++k) c[k] = 0.0;
}

}  // namespace

const BasisScratch& BasisModel::bases(Data& d, const VecQ& q, const VecQ& qdot) const {
  auto& own = static_cast<BasisScratch&>(*d.scratch);
  if (!cache_) {
    compute_bases(d, own, q, qdot);
    return own;
  }
  BasisCache& c = *cache_;
  if (c.valid && same_state(c.q, q) && same_state(c.qdot, qdot)) {
    d.h = c.h;
    d.J = c.J;
    d.Jdot = c.Jdot;
    return c.bases;
  }
  c.busy = true;
  compute_bases(d, c.bases, q, qdot);
  c.busy = false;
  c.q = q;
  c.qdot = qdot;
  c.h = d.h;
  c.J = d.J;
  c.Jdot = d.Jdot;
  c.valid = true;
  return c.bases;
}

bool BasisModel::kinematics_from_shared_bases(Data& d, const VecQ& q, const VecQ& qdot) const {
  if (!cache_ || cache_->busy) return false;
  (void)bases(d, q, qdot);
  return true;
}

void BasisModel::sum_dynamics(Data& d, const BasisScratch& s, const VecQ& qdot) const {
  const int n = dof_, nn = n * n, np = static_cast<int>(kinds_.size());
  set_zero(d.M.data(), nn);
  set_zero(d.C.data(), nn);
  set_zero(d.B.data(), nn);
  set_zero(d.G.data(), n);
  set_zero(d.Kq.data(), n);
  for (int j = 0; j < np; ++j) {
    const auto u = static_cast<std::size_t>(j);
    const double th = theta_[j];
    switch (kinds_[u]) {
      case ParamKind::Inertial:
        add_scaled(d.M.data(), th, s.M[u].data(), nn);
        add_scaled(d.C.data(), th, s.C[u].data(), nn);
        add_scaled(d.G.data(), th, s.G[u].data(), n);
        break;
      case ParamKind::Stiffness:
        add_scaled(d.Kq.data(), th, s.Kq[u].data(), n);
        break;
      case ParamKind::Damping:
        for (int r = 0; r < n; ++r) d.B(r, r) += th * s.Bd[u][r];
        break;
    }
  }
  for (int r = 0; r < n; ++r) d.Bqdot[r] = d.B(r, r) * qdot[r];
}

void BasisModel::compute_dynamics(Data& d, const VecQ& q, const VecQ& qdot) const {
  eigen_assert(q.size() == dof_ && qdot.size() == dof_);
  sum_dynamics(d, bases(d, q, qdot), qdot);
}

void BasisModel::compute_regressor(Data& d, const VecQ& q, const VecQ& qdot, const VecQ& v, const VecQ& a) const {
  eigen_assert(q.size() == dof_ && qdot.size() == dof_ && v.size() == dof_ && a.size() == dof_);
  const BasisScratch& s = bases(d, q, qdot);
  sum_dynamics(d, s, qdot);
  const int n = dof_, np = static_cast<int>(kinds_.size());
  for (int j = 0; j < np; ++j) {
    const auto u = static_cast<std::size_t>(j);
    switch (kinds_[u]) {
      case ParamKind::Inertial: {
        // M_j a + C_j v + G_j with the operation order of Eigen's (non-FMA) matrix-vector
        // product, which the shipped scenarios were validated with: they are sensitive to
        // the last bit (docs/model.md). Each product accumulates over columns from zero.
        // Column by column (contiguous), each row still summed over c = 0, 1, ... in order.
        const double* Mj = s.M[u].data();
        const double* Cj = s.C[u].data();
        std::array<double, kMaxDof> ma, cv;  // NOLINT: the first n entries are zeroed below
        for (int r = 0; r < n; ++r) ma[static_cast<std::size_t>(r)] = cv[static_cast<std::size_t>(r)] = 0.0;
        for (int c = 0; c < n; ++c) {
          const double ac = a[c], vc = v[c];
          for (int r = 0; r < n; ++r) {
            ma[static_cast<std::size_t>(r)] += Mj[c * n + r] * ac;
            cv[static_cast<std::size_t>(r)] += Cj[c * n + r] * vc;
          }
        }
        for (int r = 0; r < n; ++r)
          d.Y(r, j) = (ma[static_cast<std::size_t>(r)] + cv[static_cast<std::size_t>(r)]) + s.G[u][r];
        break;
      }
      case ParamKind::Stiffness:
        for (int r = 0; r < n; ++r) d.Y(r, j) = s.Kq[u][r];
        break;
      case ParamKind::Damping:
        for (int r = 0; r < n; ++r) d.Y(r, j) = s.Bd[u][r] * v[r];
        break;
    }
  }
}

std::unique_ptr<Model> BasisModel::with_params_sharing_bases(const VecP& theta) const {
  auto m = with_params(theta);
  auto* b = dynamic_cast<BasisModel*>(m.get());
  // share_bases only links the caches (mutable here): this model's results are unchanged.
  if (b != nullptr)
    (void)share_bases(const_cast<BasisModel&>(*this), *b);  // NOLINT(cppcoreguidelines-pro-type-const-cast)
  return m;
}

bool share_bases(BasisModel& a, BasisModel& b) {
  if (typeid(a) != typeid(b) || a.dof() != b.dof() || a.task_dim() != b.task_dim() || a.kinds_ != b.kinds_)
    return false;
  const int n = a.dof();
  Data da = a.make_data(), db = b.make_data();
  auto& sa = static_cast<BasisScratch&>(*da.scratch);
  auto& sb = static_cast<BasisScratch&>(*db.scratch);
  for (int trial = 0; trial < 2; ++trial) {
    VecQ q(n), qd(n);
    for (int i = 0; i < n; ++i) {
      q[i] = 0.3 + 0.17 * i - 0.61 * trial;  // generic states, away from theta = 0
      qd[i] = -0.4 + 0.23 * i + 0.5 * trial;
    }
    a.compute_bases(da, sa, q, qd);
    b.compute_bases(db, sb, q, qd);
    bool same = da.h == db.h && da.J == db.J && da.Jdot == db.Jdot;
    for (std::size_t j = 0; same && j < a.kinds_.size(); ++j) {
      switch (a.kinds_[j]) {
        case ParamKind::Inertial:
          same = sa.M[j] == sb.M[j] && sa.C[j] == sb.C[j] && sa.G[j] == sb.G[j];
          break;
        case ParamKind::Stiffness:
          same = sa.Kq[j] == sb.Kq[j];
          break;
        case ParamKind::Damping:
          same = sa.Bd[j] == sb.Bd[j];
          break;
      }
    }
    if (!same) return false;
  }
  auto cache = a.cache_ ? a.cache_ : (b.cache_ ? b.cache_ : std::make_shared<BasisCache>());
  if (!cache->bases.M.size()) {
    cache->bases = std::move(sa);
    cache->q = VecQ::Zero(n);
    cache->qdot = VecQ::Zero(n);
    cache->h = da.h;
    cache->J = da.J;
    cache->Jdot = da.Jdot;
  }
  cache->valid = false;
  a.cache_ = cache;
  b.cache_ = cache;
  return true;
}

}  // namespace teleop::model
