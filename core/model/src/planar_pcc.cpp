#include "teleop/model/planar_pcc.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "planar_chain.hpp"
#include "teleop/model/point_terms.hpp"

namespace teleop::model {
namespace detail {

std::vector<std::string> pcc_theta_names(std::size_t n, bool shared, const std::vector<std::string>& extra_masses) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < n; ++i) names.push_back("m_" + std::to_string(i + 1));
  names.insert(names.end(), extra_masses.begin(), extra_masses.end());
  if (shared) {
    names.emplace_back("k");
    names.emplace_back("beta");
  } else {
    for (std::size_t i = 0; i < n; ++i) names.push_back("k_" + std::to_string(i + 1));
    for (std::size_t i = 0; i < n; ++i) names.push_back("beta_" + std::to_string(i + 1));
  }
  return names;
}

void check_pcc_segments(const std::vector<PccSegment>& segs, bool shared, std::size_t extra, const char* who) {
  const std::string w(who);
  if (segs.empty() || segs.size() > static_cast<std::size_t>(kMaxDof)) throw std::invalid_argument(w + ": need 1..36 segments");
  for (const auto& s : segs) {
    if (!(s.length > 0.0) || s.diameter < 0.0 || s.mass < 0.0 || s.stiffness < 0.0 || s.damping < 0.0) {
      throw std::invalid_argument(w + ": segment length must be > 0, diameter/mass/k/beta >= 0");
    }
    if (shared && (s.stiffness != segs[0].stiffness || s.damping != segs[0].damping)) {
      throw std::invalid_argument(w + ": shared_elastic needs equal k and beta on every segment");
    }
  }
  if (segs.size() + extra + (shared ? 2 : 2 * segs.size()) > static_cast<std::size_t>(kMaxParams)) {
    throw std::invalid_argument(w + ": Theta longer than 16; use shared_elastic");
  }
}

}  // namespace detail

namespace {
using planar::Vec2;

std::vector<ParamKind> kinds(std::size_t n, bool shared) {
  std::vector<ParamKind> k(n, ParamKind::Inertial);
  k.insert(k.end(), shared ? 1 : n, ParamKind::Stiffness);
  k.insert(k.end(), shared ? 1 : n, ParamKind::Damping);
  return k;
}

VecP theta(const PlanarPccParams& p) {
  detail::check_pcc_segments(p.segments, p.shared_elastic, 0, "planar_pcc");
  const int n = static_cast<int>(p.segments.size());
  VecP t(n + (p.shared_elastic ? 2 : 2 * n));
  for (int i = 0; i < n; ++i) t[i] = p.segments[static_cast<std::size_t>(i)].mass;
  if (p.shared_elastic) {
    t[n] = p.segments[0].stiffness;
    t[n + 1] = p.segments[0].damping;
  } else {
    for (int i = 0; i < n; ++i) {
      t[n + i] = p.segments[static_cast<std::size_t>(i)].stiffness;
      t[2 * n + i] = p.segments[static_cast<std::size_t>(i)].damping;
    }
  }
  return t;
}
}  // namespace

PlanarPcc::PlanarPcc(std::string name, const PlanarPccParams& p)
    : BasisModel(std::move(name), static_cast<int>(p.segments.size()), 2, static_cast<int>(p.segments.size()),
                 detail::pcc_theta_names(p.segments.size(), p.shared_elastic, {}),
                 kinds(p.segments.size(), p.shared_elastic), theta(p)),
      p_(p), quad_(gauss_legendre_01(p.quadrature_order)) {}

std::unique_ptr<Model> PlanarPcc::with_params(const VecP& t) const {
  if (t.size() != num_params()) {
    throw std::invalid_argument("planar_pcc: wrong Theta size: expected " + std::to_string(num_params()) +
                                ", got " + std::to_string(t.size()));
  }
  PlanarPccParams p = p_;
  const int n = static_cast<int>(p.segments.size());
  for (int i = 0; i < n; ++i) {
    auto& seg = p.segments[static_cast<std::size_t>(i)];
    seg.mass = t[i];
    seg.stiffness = p.shared_elastic ? t[n] : t[n + i];
    seg.damping = p.shared_elastic ? t[n + 1] : t[2 * n + i];
  }
  return std::make_unique<PlanarPcc>(std::string(name()), p);
}

void PlanarPcc::compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const {
  const int n = dof();
  std::array<planar::Coord, kMaxDof> co;
  planar::Frame f{p_.base_position, Vec2::Zero(), p_.base_angle, 0.0};
  for (int i = 0; i < n; ++i) {
    Vec2 p, pd;
    planar::segment_point(p_.segments[static_cast<std::size_t>(i)].length, q[i], qdot[i], 1.0, f, p, pd,
                          co[static_cast<std::size_t>(i)]);
    f = {p, pd, f.beta + q[i], f.betad + qdot[i]};
  }
  d.h = f.e;
  for (int a = 0; a < n; ++a) {
    d.J.col(a) = planar::S(f.e) + co[static_cast<std::size_t>(a)].c;
    d.Jdot.col(a) = planar::S(f.ed) + co[static_cast<std::size_t>(a)].cd;
  }
}

void PlanarPcc::compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const {
  const int n = dof();
  std::array<planar::Coord, kMaxDof> co;
  PointColumns<2> jp, jdp;
  planar::Frame f{p_.base_position, Vec2::Zero(), p_.base_angle, 0.0};
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double L = p_.segments[ui].length, D = p_.segments[ui].diameter;
    MatQ& Mi = s.M[ui];
    MatQ& Ci = s.C[ui];
    VecQ& Gi = s.G[ui];
    Mi.setZero();
    Ci.setZero();
    Gi.setZero();
    const int na = i + 1;
    for (std::size_t k = 0; k < quad_.nodes.size(); ++k) {
      Vec2 p, pd;
      planar::segment_point(L, q[i], qdot[i], quad_.nodes[k], f, p, pd, co[ui]);
      for (int a = 0; a < na; ++a) {
        const auto ua = static_cast<std::size_t>(a);
        jp[ua] = planar::S(p) + co[ua].c;
        jdp[ua] = planar::S(pd) + co[ua].cd;
      }
      add_point_terms<2>(Mi, Ci, jp, jdp, na, quad_.weights[k]);
      add_gravity_terms<2>(Gi, jp, na, quad_.weights[k], p_.gravity);
    }
    // Width term (3.2.2): int rho (d D)^2 dd = m D^2/12 times alpha-dot^2, with
    // d alpha / d q = [1 .. 1, s, 0 ..]; its integral over s is exact here.
    const double w = D * D / 12.0;
    for (int a = 0; a < i; ++a) {
      for (int b = 0; b < i; ++b) Mi(a, b) += w;
      Mi(a, i) += 0.5 * w;
      Mi(i, a) += 0.5 * w;
    }
    Mi(i, i) += w / 3.0;
    Vec2 p, pd;
    planar::segment_point(L, q[i], qdot[i], 1.0, f, p, pd, co[ui]);
    f = {p, pd, f.beta + q[i], f.betad + qdot[i]};
  }
  d.h = f.e;
  for (int a = 0; a < n; ++a) {
    d.J.col(a) = planar::S(f.e) + co[static_cast<std::size_t>(a)].c;
    d.Jdot.col(a) = planar::S(f.ed) + co[static_cast<std::size_t>(a)].cd;
  }
  const int ne = p_.shared_elastic ? 1 : n;
  for (int j = 0; j < ne; ++j) {
    VecQ& kq = s.Kq[static_cast<std::size_t>(n + j)];
    VecQ& bd = s.Bd[static_cast<std::size_t>(n + ne + j)];
    kq.setZero();
    bd.setZero();
    for (int i = 0; i < n; ++i) {
      if (!p_.shared_elastic && i != j) continue;
      kq[i] = q[i];
      bd[i] = 1.0;
    }
  }
}

double PlanarPcc::potential_energy(const VecQ& q) const {
  planar::Frame f{p_.base_position, Vec2::Zero(), p_.base_angle, 0.0};
  planar::Coord co;
  double P = 0.0;
  for (int i = 0; i < dof(); ++i) {
    const auto& seg = p_.segments[static_cast<std::size_t>(i)];
    Vec2 p, pd;
    for (std::size_t k = 0; k < quad_.nodes.size(); ++k) {
      planar::segment_point(seg.length, q[i], 0.0, quad_.nodes[k], f, p, pd, co);
      P -= seg.mass * quad_.weights[k] * p_.gravity.dot(p);  // (3.2.2) P_g, width terms cancel
    }
    P += 0.5 * seg.stiffness * q[i] * q[i];
    planar::segment_point(seg.length, q[i], 0.0, 1.0, f, p, pd, co);
    f = {p, pd, f.beta + q[i], 0.0};
  }
  return P;
}

void PlanarPcc::body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const {
  MatXQ unused;
  body_point_rate(q, VecQ::Zero(q.size()), body, s, p, Jp, unused);
}

void PlanarPcc::body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                                MatXQ& Jpdot) const {
  const int n = dof();
  body = std::clamp(body, 0, n - 1);
  std::array<planar::Coord, kMaxDof> co;
  planar::Frame f{p_.base_position, Vec2::Zero(), p_.base_angle, 0.0};
  Vec2 pt, pd;
  for (int i = 0; i <= body; ++i) {
    planar::segment_point(p_.segments[static_cast<std::size_t>(i)].length, q[i], qdot[i], i == body ? s : 1.0, f,
                          pt, pd, co[static_cast<std::size_t>(i)]);
    f = {pt, pd, f.beta + q[i], f.betad + qdot[i]};
  }
  p = pt;
  Jp.setZero(2, n);
  Jpdot.setZero(2, n);
  for (int a = 0; a <= body; ++a) {
    Jp.col(a) = planar::S(pt) + co[static_cast<std::size_t>(a)].c;
    Jpdot.col(a) = planar::S(pd) + co[static_cast<std::size_t>(a)].cd;
  }
}

}  // namespace teleop::model
