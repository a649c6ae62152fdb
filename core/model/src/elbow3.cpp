#include "teleop/model/elbow3.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "teleop/model/point_terms.hpp"

namespace teleop::model {
namespace {
using Eigen::Matrix3d;
using Eigen::Vector3d;

VecP theta_of(const Elbow3Params& p) {
  if (p.m2 < 0.0 || p.m3 < 0.0 || p.link_radius < 0.0) {
    throw std::invalid_argument("elbow3: masses and link radius must be >= 0");
  }
  VecP t(2);
  t << p.m2, p.m3;
  return t;
}

Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }
Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }

// Columns j < n of J and Jdot for a point p (or a direction) carried by link n-1.
void columns(const auto& c, int n, const Vector3d& p, const Vector3d& pdot, bool is_direction, PointColumns<3>& j,
             PointColumns<3>& jd) {
  for (int k = 0; k < n; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const Vector3d z = c.R[uk].col(2);
    const Vector3d zd = c.w[uk].cross(z);
    if (is_direction) {
      j[uk] = z.cross(p);
      jd[uk] = zd.cross(p) + z.cross(pdot);
    } else {
      j[uk] = z.cross(p - c.o[uk]);
      jd[uk] = zd.cross(p - c.o[uk]) + z.cross(pdot - c.od[uk]);
    }
  }
}
}  // namespace

Elbow3::Elbow3(std::string name, const Elbow3Params& p)
    : BasisModel(std::move(name), 3, 3, 3, {"m_2", "m_3"}, {ParamKind::Inertial, ParamKind::Inertial}, theta_of(p)),
      p_(p) {
  base_R_ = rot_z(p.phi_base) * Eigen::AngleAxisd(p.alpha_base, Vector3d::UnitY()).toRotationMatrix();
}

std::unique_ptr<Model> Elbow3::with_params(const VecP& theta) const {
  if (theta.size() != 2) {
    throw std::invalid_argument("elbow3: wrong Theta size: expected 2, got " + std::to_string(theta.size()));
  }
  Elbow3Params p = p_;
  p.m2 = theta[0];
  p.m3 = theta[1];
  return std::make_unique<Elbow3>(std::string(name()), p);
}

void Elbow3::chain(const VecQ& q, const VecQ& qdot, Chain& c) const {
  c.R[0] = base_R_;
  c.o[0] = p_.base_position;
  c.od[0].setZero();
  c.w[0].setZero();
  for (std::size_t i = 0; i < 3; ++i) {
    const Vector3d z = c.R[i].col(2);
    const Matrix3d Rz = c.R[i] * rot_z(q[static_cast<int>(i)]);
    c.start[i] = c.o[i] + p_.d[i] * z;
    c.o[i + 1] = c.start[i] + p_.a[i] * Rz.col(0);
    c.R[i + 1] = Rz * rot_x(p_.alpha[i]);
    c.w[i + 1] = c.w[i] + z * qdot[static_cast<int>(i)];
  }
  // Origin velocities from the joint twists (joint k turns about z_{k-1} through o_{k-1}).
  for (std::size_t i = 1; i < 4; ++i) {
    c.od[i].setZero();
    for (std::size_t k = 0; k < i; ++k) {
      c.od[i] += c.R[k].col(2).cross(c.o[i] - c.o[k]) * qdot[static_cast<int>(k)];
    }
  }
}

void Elbow3::compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const {
  if (kinematics_from_shared_bases(d, q, qdot)) return;
  Chain c;
  chain(q, qdot, c);
  PointColumns<3> j, jd;
  columns(c, 3, c.o[3], c.od[3], false, j, jd);
  d.h = c.o[3];
  for (int k = 0; k < 3; ++k) {
    d.J.col(k) = j[static_cast<std::size_t>(k)];
    d.Jdot.col(k) = jd[static_cast<std::size_t>(k)];
  }
}

void Elbow3::compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const {
  Chain c;
  chain(q, qdot, c);
  PointColumns<3> j, jd;
  columns(c, 3, c.o[3], c.od[3], false, j, jd);
  d.h = c.o[3];
  for (int k = 0; k < 3; ++k) {
    d.J.col(k) = j[static_cast<std::size_t>(k)];
    d.Jdot.col(k) = jd[static_cast<std::size_t>(k)];
  }
  const double r2 = p_.link_radius * p_.link_radius;
  for (std::size_t link = 1; link < 3; ++link) {  // links 2 and 3 carry Theta_r = [m_2, m_3]
    const std::size_t t = link - 1;
    s.M[t].setZero();
    s.C[t].setZero();
    s.G[t].setZero();
    const int n = static_cast<int>(link) + 1;
    const Vector3d com = 0.5 * (c.start[link] + c.o[link + 1]);
    Vector3d comd = Vector3d::Zero();
    for (std::size_t k = 0; k <= link; ++k) {
      comd += c.R[k].col(2).cross(com - c.o[k]) * qdot[static_cast<int>(k)];
    }
    columns(c, n, com, comd, false, j, jd);
    add_point_terms<3>(s.M[t], s.C[t], j, jd, n, 1.0);
    add_gravity_terms<3>(s.G[t], j, n, 1.0, p_.gravity);
    // Second moments per unit mass along the rod axis x_i (a^2/12) and across it (r^2/4).
    const double a = p_.a[link];
    const double lam[3] = {a * a / 12.0, r2 / 4.0, r2 / 4.0};
    for (int ax = 0; ax < 3; ++ax) {
      if (lam[ax] == 0.0) continue;
      const Vector3d u = c.R[link + 1].col(ax);
      columns(c, n, u, c.w[link + 1].cross(u), true, j, jd);
      add_point_terms<3>(s.M[t], s.C[t], j, jd, n, lam[ax]);
    }
  }
}

double Elbow3::potential_energy(const VecQ& q) const {
  Chain c;
  chain(q, VecQ::Zero(3), c);
  const double m[2] = {p_.m2, p_.m3};
  double P = 0.0;
  for (std::size_t link = 1; link < 3; ++link) {
    P -= m[link - 1] * p_.gravity.dot(0.5 * (c.start[link] + c.o[link + 1]));
  }
  return P;
}

void Elbow3::body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const {
  MatXQ unused;
  body_point_rate(q, VecQ::Zero(3), body, s, p, Jp, unused);
}

void Elbow3::body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                             MatXQ& Jpdot) const {
  const auto b = static_cast<std::size_t>(std::clamp(body, 0, 2));
  Chain c;
  chain(q, qdot, c);
  const Vector3d pt = c.start[b] + s * (c.o[b + 1] - c.start[b]);
  Vector3d ptd = Vector3d::Zero();
  for (std::size_t k = 0; k <= b; ++k) ptd += c.R[k].col(2).cross(pt - c.o[k]) * qdot[static_cast<int>(k)];
  PointColumns<3> j, jd;
  const int n = static_cast<int>(b) + 1;
  columns(c, n, pt, ptd, false, j, jd);
  p = pt;
  Jp.setZero(3, 3);
  Jpdot.setZero(3, 3);
  for (int k = 0; k < n; ++k) {
    Jp.col(k) = j[static_cast<std::size_t>(k)];
    Jpdot.col(k) = jd[static_cast<std::size_t>(k)];
  }
}

}  // namespace teleop::model
