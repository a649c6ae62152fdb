#include "teleop/model/spatial_pcc.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "spatial_segment.hpp"
#include "teleop/model/point_terms.hpp"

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
      p_(p),
      quad_(gauss_legendre_01(p.quadrature_order)) {
  base_R_ = (Eigen::AngleAxisd(p.phi_base, Vector3d::UnitZ()) * Eigen::AngleAxisd(p.alpha_base, Vector3d::UnitY()))
                .toRotationMatrix();
}

std::unique_ptr<Model> SpatialPcc::with_params(const VecP& theta) const {
  if (theta.size() != num_params()) {
    throw std::invalid_argument("spatial_pcc: wrong Theta size: expected " + std::to_string(num_params()) + ", got " +
                                std::to_string(theta.size()));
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

// The chart gives the segment's pose and rates in its base frame (spatial_segment.hpp); the
// composition with the base frame (the chain T_base H_1^1 ... H_s^i of 4.2.1) is shared.
void SpatialPcc::segment_point(int i, double s, const Frame& base, const VecQ& q, const VecQ& qdot, Frame& out,
                               CoordTwist& tw_0, CoordTwist& tw_1) const {
  const double L = p_.segments[static_cast<std::size_t>(i)].length;
  const double q0 = q[2 * i], q1 = q[2 * i + 1], qd0 = qdot[2 * i], qd1 = qdot[2 * i + 1];
  spatial::SegmentLocal l;
  if (p_.chart == PccChart::kBendVector) {
    spatial::local_bend_vector(L, s, q0, q1, qd0, qd1, l);
  } else {
    spatial::local_bend_angle(L, s, q0, q1, qd0, qd1, l);
  }

  const Vector3d Rt = base.R * l.t;
  out.R = base.R * l.R;
  out.o = base.o + Rt;
  out.vo = base.vo + base.omega.cross(Rt) + base.R * l.tdot;

  const Vector3d W0 = base.R * l.w[0], W1 = base.R * l.w[1];
  out.omega = base.omega + W0 * qd0 + W1 * qd1;
  const Vector3d T0 = base.R * l.dt[0], T1 = base.R * l.dt[1];
  const Vector3d W0d = base.omega.cross(W0) + base.R * l.wdot[0];
  const Vector3d W1d = base.omega.cross(W1) + base.R * l.wdot[1];
  const Vector3d T0d = base.omega.cross(T0) + base.R * l.dtdot[0];
  const Vector3d T1d = base.omega.cross(T1) + base.R * l.dtdot[1];
  tw_0.W = W0;
  tw_0.Wd = W0d;
  tw_0.V = T0 - W0.cross(out.o);
  tw_0.Vd = T0d - W0d.cross(out.o) - W0.cross(out.vo);
  tw_1.W = W1;
  tw_1.Wd = W1d;
  tw_1.V = T1 - W1.cross(out.o);
  tw_1.Vd = T1d - W1d.cross(out.o) - W1.cross(out.vo);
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
    segment_point(i, 1.0, f, q, qdot, e, tw[static_cast<std::size_t>(2 * i)], tw[static_cast<std::size_t>(2 * i + 1)]);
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
    segment_point(i, 1.0, f, q, qdot, e, tw[static_cast<std::size_t>(2 * i)], tw[static_cast<std::size_t>(2 * i + 1)]);
    f = e;
  }
  d.h = f.o;
  for (int a = 0; a < 2 * n; ++a) {
    const auto& t = tw[static_cast<std::size_t>(a)];
    d.J.col(a) = t.W.cross(f.o) + t.V;
    d.Jdot.col(a) = t.Wd.cross(f.o) + t.W.cross(f.vo) + t.Vd;
  }
  // (4.2.2 erratum) K_i = diag(k_i, 0), B_i = beta_i diag(1, theta_i^2). In the bend-vector
  // chart the same energy k (u^2 + v^2) / 2 and dissipation beta |(udot, vdot)|^2 / 2 give
  // K_i = k_i I, B_i = beta_i I.
  const bool bend_vector = p_.chart == PccChart::kBendVector;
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
      if (bend_vector) {
        kq[2 * i + 1] = q[2 * i + 1];
        bd[2 * i + 1] = 1.0;
      } else {
        bd[2 * i + 1] = q[2 * i] * q[2 * i];
      }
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
    if (p_.chart == PccChart::kBendVector) P += 0.5 * seg.stiffness * q[2 * i + 1] * q[2 * i + 1];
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
    segment_point(i, 1.0, f, q, qdot, e, tw[static_cast<std::size_t>(2 * i)], tw[static_cast<std::size_t>(2 * i + 1)]);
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
