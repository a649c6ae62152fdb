#include "teleop/model/augmented.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "planar_chain.hpp"
#include "teleop/model/planar_pcc.hpp"
#include "teleop/model/point_terms.hpp"
#include "teleop/model/series.hpp"

namespace teleop::model {
namespace {
using planar::Vec2;

std::vector<ParamKind> kinds(std::size_t n, bool shared) {
  std::vector<ParamKind> k(n + 1, ParamKind::Inertial);
  k.insert(k.end(), shared ? 1 : n, ParamKind::Stiffness);
  k.insert(k.end(), shared ? 1 : n, ParamKind::Damping);
  return k;
}

std::vector<std::string> names(const AugmentedParams& p) {
  auto v = detail::pcc_theta_names(p.segments.size(), p.shared_elastic, {"m_e"});
  if (p.shared_elastic) v.back() = "d";  // the Ch. 2 name of the damping
  return v;
}

VecP theta(const AugmentedParams& p) {
  detail::check_pcc_segments(p.segments, p.shared_elastic, 1, "augmented");
  if (p.tip_mass < 0.0) throw std::invalid_argument("augmented: tip mass must be >= 0");
  const int n = static_cast<int>(p.segments.size());
  VecP t(n + 1 + (p.shared_elastic ? 2 : 2 * n));
  for (int i = 0; i < n; ++i) t[i] = p.segments[static_cast<std::size_t>(i)].mass;
  t[n] = p.tip_mass;
  if (p.shared_elastic) {
    t[n + 1] = p.segments[0].stiffness;
    t[n + 2] = p.segments[0].damping;
  } else {
    for (int i = 0; i < n; ++i) {
      t[n + 1 + i] = p.segments[static_cast<std::size_t>(i)].stiffness;
      t[2 * n + 1 + i] = p.segments[static_cast<std::size_t>(i)].damping;
    }
  }
  return t;
}

// Ends e_0..e_n of every segment with velocities, and the coordinate columns.
struct Ends {
  std::array<Vec2, kMaxDof + 1> e, ed;
  std::array<planar::Coord, kMaxDof> co;
};

void ends(const AugmentedParams& p, const VecQ& q, const VecQ& qd, Ends& out) {
  planar::Frame f{p.base_position, Vec2::Zero(), p.base_angle, 0.0};
  out.e[0] = f.e;
  out.ed[0] = f.ed;
  const auto n = p.segments.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int ii = static_cast<int>(i);
    planar::segment_point(p.segments[i].length, q[ii], qd[ii], 1.0, f, out.e[i + 1], out.ed[i + 1], out.co[i]);
    f = {out.e[i + 1], out.ed[i + 1], f.beta + q[ii], f.betad + qd[ii]};
  }
}

void point_columns(const Ends& en, int na, const Vec2& p, const Vec2& pd, PointColumns<2>& j, PointColumns<2>& jd) {
  for (int a = 0; a < na; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    j[ua] = planar::S(p) + en.co[ua].c;
    jd[ua] = planar::S(pd) + en.co[ua].cd;
  }
}
}  // namespace

Augmented::Augmented(std::string name, const AugmentedParams& p)
    : BasisModel(std::move(name), static_cast<int>(p.segments.size()), 2, static_cast<int>(p.segments.size()), names(p),
                 kinds(p.segments.size(), p.shared_elastic), theta(p)),
      p_(p) {}

std::unique_ptr<Model> Augmented::with_params(const VecP& t) const {
  if (t.size() != num_params()) {
    throw std::invalid_argument("augmented: wrong Theta size: expected " + std::to_string(num_params()) + ", got " +
                                std::to_string(t.size()));
  }
  AugmentedParams p = p_;
  const int n = static_cast<int>(p.segments.size());
  for (int i = 0; i < n; ++i) {
    auto& seg = p.segments[static_cast<std::size_t>(i)];
    seg.mass = t[i];
    seg.stiffness = p.shared_elastic ? t[n + 1] : t[n + 1 + i];
    seg.damping = p.shared_elastic ? t[n + 2] : t[2 * n + 1 + i];
  }
  p.tip_mass = t[n];
  return std::make_unique<Augmented>(std::string(name()), p);
}

Eigen::VectorXd Augmented::augmented_configuration(const Eigen::VectorXd& q) const {
  const auto n = p_.segments.size();
  Eigen::VectorXd xi(4 * static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const int ii = static_cast<int>(i);
    // L sin(q/2)/q = (L/2) G(q/2), finite at q = 0.
    const double half_chord = 0.5 * p_.segments[i].length * arc_functions(0.5 * q[ii]).G;
    xi.segment<4>(4 * ii) << 0.5 * q[ii], half_chord, half_chord, 0.5 * q[ii];
  }
  return xi;
}

void Augmented::compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const {
  if (kinematics_from_shared_bases(d, q, qdot)) return;
  Ends en;
  ends(p_, q, qdot, en);
  const int n = dof();
  const auto un = static_cast<std::size_t>(n);
  d.h = en.e[un];
  for (int a = 0; a < n; ++a) {
    d.J.col(a) = planar::S(en.e[un]) + en.co[static_cast<std::size_t>(a)].c;
    d.Jdot.col(a) = planar::S(en.ed[un]) + en.co[static_cast<std::size_t>(a)].cd;
  }
}

void Augmented::compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const {
  Ends en;
  ends(p_, q, qdot, en);
  const int n = dof();
  const auto un = static_cast<std::size_t>(n);
  PointColumns<2> j, jd;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    s.M[ui].setZero();
    s.C[ui].setZero();
    s.G[ui].setZero();
    // Chord centre (2.2): midpoint of the segment's ends.
    const Vec2 c = 0.5 * (en.e[ui] + en.e[ui + 1]), cd = 0.5 * (en.ed[ui] + en.ed[ui + 1]);
    point_columns(en, i + 1, c, cd, j, jd);
    j[ui] = 0.5 * (planar::S(en.e[ui + 1]) + en.co[ui].c);  // segment i moves only its own end
    jd[ui] = 0.5 * (planar::S(en.ed[ui + 1]) + en.co[ui].cd);
    add_point_terms<2>(s.M[ui], s.C[ui], j, jd, i + 1, 1.0);
    add_gravity_terms<2>(s.G[ui], j, i + 1, 1.0, p_.gravity);
  }
  s.M[un].setZero();
  s.C[un].setZero();
  s.G[un].setZero();
  point_columns(en, n, en.e[un], en.ed[un], j, jd);
  add_point_terms<2>(s.M[un], s.C[un], j, jd, n, 1.0);
  add_gravity_terms<2>(s.G[un], j, n, 1.0, p_.gravity);
  d.h = en.e[un];
  for (int a = 0; a < n; ++a) {
    d.J.col(a) = j[static_cast<std::size_t>(a)];
    d.Jdot.col(a) = jd[static_cast<std::size_t>(a)];
  }
  const int ne = p_.shared_elastic ? 1 : n;
  for (int jj = 0; jj < ne; ++jj) {
    VecQ& kq = s.Kq[static_cast<std::size_t>(n + 1 + jj)];
    VecQ& bd = s.Bd[static_cast<std::size_t>(n + 1 + ne + jj)];
    kq.setZero();
    bd.setZero();
    for (int i = 0; i < n; ++i) {
      if (!p_.shared_elastic && i != jj) continue;
      kq[i] = q[i];
      bd[i] = 1.0;
    }
  }
}

double Augmented::potential_energy(const VecQ& q) const {
  Ends en;
  ends(p_, q, VecQ::Zero(q.size()), en);
  const auto n = p_.segments.size();
  double P = -p_.tip_mass * p_.gravity.dot(en.e[n]);
  for (std::size_t i = 0; i < n; ++i) {
    P -= p_.segments[i].mass * p_.gravity.dot(0.5 * (en.e[i] + en.e[i + 1]));
    P += 0.5 * p_.segments[i].stiffness * q[static_cast<int>(i)] * q[static_cast<int>(i)];
  }
  return P;
}

void Augmented::body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const {
  MatXQ unused;
  body_point_rate(q, VecQ::Zero(q.size()), body, s, p, Jp, unused);
}

void Augmented::body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                                MatXQ& Jpdot) const {
  const int n = dof();
  body = std::clamp(body, 0, n - 1);
  std::array<planar::Coord, kMaxDof> co;
  planar::Frame f{p_.base_position, Vec2::Zero(), p_.base_angle, 0.0};
  Vec2 pt, pd;
  for (int i = 0; i <= body; ++i) {
    planar::segment_point(p_.segments[static_cast<std::size_t>(i)].length, q[i], qdot[i], i == body ? s : 1.0, f, pt,
                          pd, co[static_cast<std::size_t>(i)]);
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
