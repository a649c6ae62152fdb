#include "teleop/model/planar_pcc.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "planar_chain.hpp"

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
  if (segs.empty() || segs.size() > static_cast<std::size_t>(kMaxDof))
    throw std::invalid_argument(w + ": need 1..36 segments");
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
      p_(p),
      quad_(gauss_legendre_01(p.quadrature_order)) {}

std::unique_ptr<Model> PlanarPcc::with_params(const VecP& t) const {
  if (t.size() != num_params()) {
    throw std::invalid_argument("planar_pcc: wrong Theta size: expected " + std::to_string(num_params()) + ", got " +
                                std::to_string(t.size()));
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
  if (kinematics_from_shared_bases(d, q, qdot)) return;
  const int n = dof();
  planar::Chain ch(p_.base_position, p_.base_angle);
  for (int i = 0; i < n; ++i) ch.advance(p_.segments[static_cast<std::size_t>(i)].length, q[i], qdot[i]);
  d.h = ch.e;
  for (int a = 0; a < n; ++a) {
    d.J.col(a) = ch.u[static_cast<std::size_t>(a)];
    d.Jdot.col(a) = ch.ud[static_cast<std::size_t>(a)];
  }
}

// Unit-mass terms of segment i as moments of its arc: with r = p - e (e the segment's base
// point), every upstream column at p is u_a + S r (rate ud_a + S rd) and the own column is d
// (rate dd). So M_ab = int (u_a + S r).(u_b + S r) ds and its kin need only the arc integrals
// of r, rd, d, dd and of their dot products: a fixed amount of work per Gauss point, whatever
// the number of upstream coordinates (the same sums w J^T J, w J^T Jdot as point_terms.hpp).
void PlanarPcc::compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const {
  const int n = dof();
  planar::Chain ch(p_.base_position, p_.base_angle);
  const Vec2& g = p_.gravity;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double L = p_.segments[ui].length, D = p_.segments[ui].diameter;
    double m0 = 0.0, rr = 0.0, rrd = 0.0, Srd = 0.0, Srdd = 0.0, dSrd = 0.0, dd2 = 0.0, ddd = 0.0;
    Vec2 r1 = Vec2::Zero(), rd1 = Vec2::Zero(), d1 = Vec2::Zero(), dd1 = Vec2::Zero();
    for (std::size_t k = 0; k < quad_.nodes.size(); ++k) {
      const planar::ArcPoint a = ch.point(L, q[i], qdot[i], quad_.nodes[k]);
      const double w = quad_.weights[k];
      const Vec2 Sr = planar::S(a.r);
      m0 += w;
      r1 += w * a.r;
      rd1 += w * a.rd;
      d1 += w * a.d;
      dd1 += w * a.dd;
      rr += w * a.r.squaredNorm();
      rrd += w * a.r.dot(a.rd);
      Srd += w * Sr.dot(a.d);
      Srdd += w * Sr.dot(a.dd);
      dSrd += w * a.d.dot(planar::S(a.rd));
      dd2 += w * a.d.squaredNorm();
      ddd += w * a.d.dot(a.dd);
    }
    MatQ& Mi = s.M[ui];
    MatQ& Ci = s.C[ui];
    VecQ& Gi = s.G[ui];
    Mi.setZero();
    Ci.setZero();
    Gi.setZero();
    const Vec2 Sr1 = planar::S(r1), Srd1 = planar::S(rd1);
    for (int a = 0; a < i; ++a) {
      const Vec2& ua = ch.u[static_cast<std::size_t>(a)];
      const Vec2& uda = ch.ud[static_cast<std::size_t>(a)];
      for (int b = 0; b <= a; ++b) {
        const Vec2& ub = ch.u[static_cast<std::size_t>(b)];
        const double m = m0 * ua.dot(ub) + (ua + ub).dot(Sr1) + rr;
        Mi(a, b) = m;
        Mi(b, a) = m;
      }
      for (int b = 0; b < i; ++b) {
        const Vec2& udb = ch.ud[static_cast<std::size_t>(b)];
        Ci(a, b) = m0 * ua.dot(udb) + ua.dot(Srd1) + udb.dot(Sr1) + rrd;
      }
      Mi(a, i) = Mi(i, a) = ua.dot(d1) + Srd;
      Ci(a, i) = ua.dot(dd1) + Srdd;
      Ci(i, a) = d1.dot(uda) + dSrd;
      Gi(a) = -(m0 * ua + Sr1).dot(g);
    }
    Mi(i, i) = dd2;
    Ci(i, i) = ddd;
    Gi(i) = -d1.dot(g);
    // Width term (3.2.2): int rho (d D)^2 dd = m D^2/12 times alpha-dot^2, with
    // d alpha / d q = [1 .. 1, s, 0 ..]; its integral over s is exact here.
    const double w = D * D / 12.0;
    for (int a = 0; a < i; ++a) {
      for (int b = 0; b < i; ++b) Mi(a, b) += w;
      Mi(a, i) += 0.5 * w;
      Mi(i, a) += 0.5 * w;
    }
    Mi(i, i) += w / 3.0;
    ch.advance(L, q[i], qdot[i]);
  }
  d.h = ch.e;
  for (int a = 0; a < n; ++a) {
    d.J.col(a) = ch.u[static_cast<std::size_t>(a)];
    d.Jdot.col(a) = ch.ud[static_cast<std::size_t>(a)];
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
  planar::Chain ch(p_.base_position, p_.base_angle);
  double P = 0.0;
  for (int i = 0; i < dof(); ++i) {
    const auto& seg = p_.segments[static_cast<std::size_t>(i)];
    Vec2 r1 = Vec2::Zero();
    double m0 = 0.0;
    for (std::size_t k = 0; k < quad_.nodes.size(); ++k) {
      r1 += quad_.weights[k] * ch.point(seg.length, q[i], 0.0, quad_.nodes[k]).r;
      m0 += quad_.weights[k];
    }
    P -= seg.mass * p_.gravity.dot(m0 * ch.e + r1);  // (3.2.2) P_g, width terms cancel
    P += 0.5 * seg.stiffness * q[i] * q[i];
    ch.advance(seg.length, q[i], 0.0);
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
  planar::Chain ch(p_.base_position, p_.base_angle);
  for (int i = 0; i <= body; ++i)
    ch.advance(p_.segments[static_cast<std::size_t>(i)].length, q[i], qdot[i], i == body ? s : 1.0);
  p = ch.e;
  Jp.setZero(2, n);
  Jpdot.setZero(2, n);
  for (int a = 0; a <= body; ++a) {
    Jp.col(a) = ch.u[static_cast<std::size_t>(a)];
    Jpdot.col(a) = ch.ud[static_cast<std::size_t>(a)];
  }
}

}  // namespace teleop::model
