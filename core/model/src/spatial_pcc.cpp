#include "teleop/model/spatial_pcc.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "teleop/model/point_terms.hpp"
#include "teleop/model/series.hpp"

namespace teleop::model {
namespace {

constexpr int kMaxSegments = kMaxDof / 2;

int checked_segments(const SpatialPccParams& p) {
  const int n = static_cast<int>(p.segments.size());
  if (n < 1 || n > kMaxSegments) throw std::invalid_argument("spatial_pcc: need 1..18 segments");
  for (const auto& s : p.segments) {
    if (!(s.length > 0.0) || s.diameter < 0.0 || s.mass < 0.0 || s.stiffness < 0.0 || s.damping < 0.0) {
      throw std::invalid_argument("spatial_pcc: segment length must be > 0, diameter/mass/k/beta >= 0");
    }
    if (p.shared_elastic && (s.stiffness != p.segments[0].stiffness || s.damping != p.segments[0].damping)) {
      throw std::invalid_argument("spatial_pcc: shared_elastic needs equal k and beta on every segment");
    }
  }
  if (n + (p.shared_elastic ? 2 : 2 * n) > kMaxParams) {
    throw std::invalid_argument("spatial_pcc: Theta longer than 16; use shared_elastic");
  }
  return n;
}

std::vector<std::string> names_of(const SpatialPccParams& p) {
  std::vector<std::string> names;
  const auto n = p.segments.size();
  for (std::size_t i = 0; i < n; ++i) names.push_back("m_" + std::to_string(i + 1));
  if (p.shared_elastic) {
    names.emplace_back("k");
    names.emplace_back("beta");
  } else {
    for (std::size_t i = 0; i < n; ++i) names.push_back("k_" + std::to_string(i + 1));
    for (std::size_t i = 0; i < n; ++i) names.push_back("beta_" + std::to_string(i + 1));
  }
  return names;
}

std::vector<ParamKind> kinds_of(const SpatialPccParams& p) {
  const auto n = p.segments.size();
  std::vector<ParamKind> k(n, ParamKind::Inertial);
  const std::size_t e = p.shared_elastic ? 1 : n;
  k.insert(k.end(), e, ParamKind::Stiffness);
  k.insert(k.end(), e, ParamKind::Damping);
  return k;
}

VecP theta_of(const SpatialPccParams& p) {
  const auto names = names_of(p);
  VecP t(static_cast<int>(names.size()));
  const int n = static_cast<int>(p.segments.size());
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

using Eigen::Matrix3d;
using Eigen::Vector3d;

}  // namespace

SpatialPcc::SpatialPcc(std::string name, const SpatialPccParams& p)
    : BasisModel(std::move(name), 2 * checked_segments(p), 3, static_cast<int>(p.segments.size()), names_of(p),
                 kinds_of(p), theta_of(p)),
      p_(p), quad_(gauss_legendre_01(p.quadrature_order)) {
  base_R_ = (Eigen::AngleAxisd(p.phi_base, Vector3d::UnitZ()) * Eigen::AngleAxisd(p.alpha_base, Vector3d::UnitY()))
                .toRotationMatrix();
}

std::unique_ptr<Model> SpatialPcc::with_params(const VecP& theta) const {
  if (theta.size() != num_params()) {
    throw std::invalid_argument("spatial_pcc: wrong Theta size: expected " + std::to_string(num_params()) +
                                ", got " + std::to_string(theta.size()));
  }
  SpatialPccParams p = p_;
  const int n = static_cast<int>(p.segments.size());
  for (int i = 0; i < n; ++i) {
    auto& seg = p.segments[static_cast<std::size_t>(i)];
    seg.mass = theta[i];
    seg.stiffness = p.shared_elastic ? theta[n] : theta[n + i];
    seg.damping = p.shared_elastic ? theta[n + 1] : theta[2 * n + i];
  }
  return std::make_unique<SpatialPcc>(std::string(name()), p);
}

// (4.2.1): R_s = Rz(phi) Ry(theta s) Rz(-phi), t_s = L [c_phi s F, s_phi s F, s G](theta s).
// Spatial angular velocity of R_s per coordinate: w_theta = s Rz(phi) e_y,
// w_phi = e_z - R_s e_z; every partial below is differentiated by hand.
void SpatialPcc::segment_point(int i, double s, const Frame& base, const VecQ& q, const VecQ& qdot, Frame& out,
                               CoordTwist& tw_th, CoordTwist& tw_ph) const {
  const double L = p_.segments[static_cast<std::size_t>(i)].length;
  const double th = q[2 * i], ph = q[2 * i + 1], thd = qdot[2 * i], phd = qdot[2 * i + 1];
  const double x = th * s;
  const ArcFunctions a = arc_functions(x);
  const double f = s * a.F, ft = s * s * a.dF, ftt = s * s * s * a.ddF;
  const double g = s * a.G, gt = s * s * a.dG, gtt = s * s * s * a.ddG;
  const double cp = std::cos(ph), sp = std::sin(ph);
  const double sa = x * a.G, omc = x * a.F, ca = 1.0 - omc;  // sin, 1 - cos, cos of theta s

  const Vector3d t(L * cp * f, L * sp * f, L * g);
  const Vector3d dt_th(L * cp * ft, L * sp * ft, L * gt);
  const Vector3d dt_ph(-L * sp * f, L * cp * f, 0.0);
  const Vector3d dt_thth(L * cp * ftt, L * sp * ftt, L * gtt);
  const Vector3d dt_thph(-L * sp * ft, L * cp * ft, 0.0);
  const Vector3d dt_phph(-L * cp * f, -L * sp * f, 0.0);
  const Vector3d w_th(-s * sp, s * cp, 0.0);
  const Vector3d dw_th_ph(-s * cp, -s * sp, 0.0);
  const Vector3d w_ph(-cp * sa, -sp * sa, omc);
  const Vector3d dw_ph_th(-s * cp * ca, -s * sp * ca, s * sa);
  const Vector3d dw_ph_ph(sp * sa, -cp * sa, 0.0);

  Matrix3d Rl;
  Rl << cp * cp * ca + sp * sp, -cp * sp * omc, cp * sa, -sp * cp * omc, sp * sp * ca + cp * cp, sp * sa, -sa * cp,
      -sa * sp, ca;

  const Vector3d tdot = dt_th * thd + dt_ph * phd;
  const Vector3d Rt = base.R * t;
  out.R = base.R * Rl;
  out.o = base.o + Rt;
  out.vo = base.vo + base.omega.cross(Rt) + base.R * tdot;

  const Vector3d Wt = base.R * w_th, Wp = base.R * w_ph;
  out.omega = base.omega + Wt * thd + Wp * phd;
  const Vector3d Tt = base.R * dt_th, Tp = base.R * dt_ph;
  const Vector3d Wtd = base.omega.cross(Wt) + base.R * (dw_th_ph * phd);
  const Vector3d Wpd = base.omega.cross(Wp) + base.R * (dw_ph_th * thd + dw_ph_ph * phd);
  const Vector3d Ttd = base.omega.cross(Tt) + base.R * (dt_thth * thd + dt_thph * phd);
  const Vector3d Tpd = base.omega.cross(Tp) + base.R * (dt_thph * thd + dt_phph * phd);
  tw_th.W = Wt;
  tw_th.Wd = Wtd;
  tw_th.V = Tt - Wt.cross(out.o);
  tw_th.Vd = Ttd - Wtd.cross(out.o) - Wt.cross(out.vo);
  tw_ph.W = Wp;
  tw_ph.Wd = Wpd;
  tw_ph.V = Tp - Wp.cross(out.o);
  tw_ph.Vd = Tpd - Wpd.cross(out.o) - Wp.cross(out.vo);
}

namespace {
// Columns of J and Jdot of a point (or, with is_direction, a unit vector carried by the
// frame) from the coordinate twists.
inline void columns(const std::array<SpatialPcc::CoordTwist, kMaxDof>& tw, int n, const Vector3d& p,
                    const Vector3d& pdot, bool is_direction, PointColumns<3>& j, PointColumns<3>& jd) {
  for (int a = 0; a < n; ++a) {
    const auto& t = tw[static_cast<std::size_t>(a)];
    auto& ja = j[static_cast<std::size_t>(a)];
    auto& jda = jd[static_cast<std::size_t>(a)];
    ja = t.W.cross(p);
    jda = t.Wd.cross(p) + t.W.cross(pdot);
    if (!is_direction) {
      ja += t.V;
      jda += t.Vd;
    }
  }
}
}  // namespace

void SpatialPcc::compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const {
  if (kinematics_from_shared_bases(d, q, qdot)) return;
  const int n = static_cast<int>(p_.segments.size());
  std::array<CoordTwist, kMaxDof> tw;
  Frame f{base_R_, p_.base_position, Vector3d::Zero(), Vector3d::Zero()};
  for (int i = 0; i < n; ++i) {
    Frame e;
    segment_point(i, 1.0, f, q, qdot, e, tw[static_cast<std::size_t>(2 * i)],
                  tw[static_cast<std::size_t>(2 * i + 1)]);
    f = e;
  }
  d.h = f.o;
  for (int a = 0; a < 2 * n; ++a) {
    const auto& t = tw[static_cast<std::size_t>(a)];
    d.J.col(a) = t.W.cross(f.o) + t.V;
    d.Jdot.col(a) = t.Wd.cross(f.o) + t.W.cross(f.vo) + t.Vd;
  }
}

void SpatialPcc::compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const {
  const int n = static_cast<int>(p_.segments.size());
  std::array<CoordTwist, kMaxDof> tw;
  PointColumns<3> jp, jdp, jx, jdx, jy, jdy;
  Frame f{base_R_, p_.base_position, Vector3d::Zero(), Vector3d::Zero()};
  const auto nq = quad_.nodes.size();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    MatQ& Mi = s.M[ui];
    MatQ& Ci = s.C[ui];
    VecQ& Gi = s.G[ui];
    Mi.setZero();
    Ci.setZero();
    Gi.setZero();
    const int na = 2 * i + 2;
    // Cross-section second moment per unit mass: int rho (dD/2)^2 cos^2 b = m D^2/16 (4.2.2).
    const double D = p_.segments[ui].diameter;
    const double kappa = D * D / 16.0;
    for (std::size_t k = 0; k < nq; ++k) {
      Frame e;
      segment_point(i, quad_.nodes[k], f, q, qdot, e, tw[static_cast<std::size_t>(2 * i)],
                    tw[static_cast<std::size_t>(2 * i + 1)]);
      const double w = quad_.weights[k];
      columns(tw, na, e.o, e.vo, false, jp, jdp);
      add_point_terms<3>(Mi, Ci, jp, jdp, na, w);
      add_gravity_terms<3>(Gi, jp, na, w, p_.gravity);
      if (kappa > 0.0) {
        const Vector3d ux = e.R.col(0), uy = e.R.col(1);
        columns(tw, na, ux, e.omega.cross(ux), true, jx, jdx);
        columns(tw, na, uy, e.omega.cross(uy), true, jy, jdy);
        add_point_terms<3>(Mi, Ci, jx, jdx, na, w * kappa);
        add_point_terms<3>(Mi, Ci, jy, jdy, na, w * kappa);
      }
    }
    Frame e;
    segment_point(i, 1.0, f, q, qdot, e, tw[static_cast<std::size_t>(2 * i)],
                  tw[static_cast<std::size_t>(2 * i + 1)]);
    f = e;
  }
  d.h = f.o;
  for (int a = 0; a < 2 * n; ++a) {
    const auto& t = tw[static_cast<std::size_t>(a)];
    d.J.col(a) = t.W.cross(f.o) + t.V;
    d.Jdot.col(a) = t.Wd.cross(f.o) + t.W.cross(f.vo) + t.Vd;
  }
  // (4.2.2 erratum) K_i = diag(k_i, 0), B_i = beta_i diag(1, theta_i^2).
  const int e0 = n, ne = p_.shared_elastic ? 1 : n;
  for (int j = 0; j < ne; ++j) {
    VecQ& kq = s.Kq[static_cast<std::size_t>(e0 + j)];
    VecQ& bd = s.Bd[static_cast<std::size_t>(e0 + ne + j)];
    kq.setZero();
    bd.setZero();
    for (int i = 0; i < n; ++i) {
      if (!p_.shared_elastic && i != j) continue;
      kq[2 * i] = q[2 * i];
      bd[2 * i] = 1.0;
      bd[2 * i + 1] = q[2 * i] * q[2 * i];
    }
  }
}

double SpatialPcc::potential_energy(const VecQ& q) const {
  const int n = static_cast<int>(p_.segments.size());
  const VecQ zero = VecQ::Zero(q.size());
  CoordTwist t0, t1;
  Frame f{base_R_, p_.base_position, Vector3d::Zero(), Vector3d::Zero()};
  double P = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto& seg = p_.segments[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < quad_.nodes.size(); ++k) {
      Frame e;
      segment_point(i, quad_.nodes[k], f, q, zero, e, t0, t1);
      P -= seg.mass * quad_.weights[k] * p_.gravity.dot(e.o);  // (4.2.2) P_g, cross-section terms cancel
    }
    P += 0.5 * seg.stiffness * q[2 * i] * q[2 * i];
    Frame e;
    segment_point(i, 1.0, f, q, zero, e, t0, t1);
    f = e;
  }
  return P;
}

void SpatialPcc::body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const {
  MatXQ unused;
  body_point_rate(q, VecQ::Zero(q.size()), body, s, p, Jp, unused);
}

void SpatialPcc::body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                                 MatXQ& Jpdot) const {
  const int n = static_cast<int>(p_.segments.size());
  body = std::clamp(body, 0, n - 1);
  std::array<CoordTwist, kMaxDof> tw;
  Frame f{base_R_, p_.base_position, Vector3d::Zero(), Vector3d::Zero()};
  for (int i = 0; i < body; ++i) {
    Frame e;
    segment_point(i, 1.0, f, q, qdot, e, tw[static_cast<std::size_t>(2 * i)],
                  tw[static_cast<std::size_t>(2 * i + 1)]);
    f = e;
  }
  Frame e;
  segment_point(body, s, f, q, qdot, e, tw[static_cast<std::size_t>(2 * body)],
                tw[static_cast<std::size_t>(2 * body + 1)]);
  p = e.o;
  Jp.setZero(3, 2 * n);
  Jpdot.setZero(3, 2 * n);
  for (int a = 0; a < 2 * body + 2; ++a) {
    const auto& t = tw[static_cast<std::size_t>(a)];
    Jp.col(a) = t.W.cross(e.o) + t.V;
    Jpdot.col(a) = t.Wd.cross(e.o) + t.W.cross(e.vo) + t.Vd;
  }
}

}  // namespace teleop::model
