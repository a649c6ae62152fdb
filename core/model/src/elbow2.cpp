#include "teleop/model/elbow2.hpp"

#include <cmath>
#include <stdexcept>

namespace teleop::model {
namespace {

std::vector<std::string> theta_names(Elbow2Params::ThetaSet set) {
  if (set == Elbow2Params::ThetaSet::Minimal) return {"Theta_1", "Theta_2", "Theta_3"};
  return {"m_1", "m_2", "I_1", "I_2"};
}

VecP theta_values(const Elbow2Params& p, const std::array<double, 3>& tmin) {
  if (p.theta_set == Elbow2Params::ThetaSet::Minimal) {
    VecP t(3);
    t << tmin[0], tmin[1], tmin[2];
    return t;
  }
  VecP t(4);
  t << p.mass[0], p.mass[1], p.inertia[0], p.inertia[1];
  return t;
}

std::array<double, 3> minimal_of(const Elbow2Params& p) {
  const double l1 = p.length[0], l2 = p.length[1];
  return {0.25 * p.mass[0] * l1 * l1 + p.mass[1] * (l1 * l1 + 0.25 * l2 * l2) + p.inertia[0] + p.inertia[1],
          0.5 * p.mass[1] * l1 * l2, 0.25 * p.mass[1] * l2 * l2 + p.inertia[1]};
}

const Elbow2Params& checked(const Elbow2Params& p) {
  if (!(p.length[0] > 0.0 && p.length[1] > 0.0)) throw std::invalid_argument("elbow2: link lengths must be > 0");
  if (p.mass[0] < 0.0 || p.mass[1] < 0.0 || p.inertia[0] < 0.0 || p.inertia[1] < 0.0) {
    throw std::invalid_argument("elbow2: masses and inertias must be >= 0");
  }
  return p;
}

}  // namespace

Elbow2::Elbow2(std::string name, const Elbow2Params& p) : Elbow2(std::move(name), checked(p), minimal_of(p)) {}

Elbow2::Elbow2(std::string name, const Elbow2Params& p, const std::array<double, 3>& theta_min)
    : BasisModel(std::move(name), 2, 2, 2, theta_names(p.theta_set),
                 std::vector<ParamKind>(p.theta_set == Elbow2Params::ThetaSet::Minimal ? 3 : 4, ParamKind::Inertial),
                 theta_values(p, theta_min)),
      p_(p),
      theta_min_(theta_min) {}

std::array<double, 3> Elbow2::minimal_params() const { return theta_min_; }

std::array<std::array<double, 3>, 4> Elbow2::minimal_from_physical() const {
  const double l1 = p_.length[0], l2 = p_.length[1];
  return {{{0.25 * l1 * l1, 0.0, 0.0},
           {l1 * l1 + 0.25 * l2 * l2, 0.5 * l1 * l2, 0.25 * l2 * l2},
           {1.0, 0.0, 0.0},
           {1.0, 0.0, 1.0}}};
}

std::unique_ptr<Model> Elbow2::with_params(const VecP& theta) const {
  if (theta.size() != num_params()) {
    throw std::invalid_argument("elbow2: wrong Theta size: expected " + std::to_string(num_params()) + ", got " +
                                std::to_string(theta.size()));
  }
  if (p_.theta_set == Elbow2Params::ThetaSet::Minimal) {
    return std::unique_ptr<Model>(new Elbow2(std::string(name()), p_, {theta[0], theta[1], theta[2]}));
  }
  Elbow2Params p = p_;
  p.mass = {theta[0], theta[1]};
  p.inertia = {theta[2], theta[3]};
  return std::make_unique<Elbow2>(std::string(name()), p);
}

void Elbow2::compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const {
  if (kinematics_from_shared_bases(d, q, qdot)) return;
  const double l1 = p_.length[0], l2 = p_.length[1];
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c12 = std::cos(q[0] + q[1]), s12 = std::sin(q[0] + q[1]);
  const double w1 = qdot[0], w12 = qdot[0] + qdot[1];
  d.h << l1 * c1 + l2 * c12, l1 * s1 + l2 * s12;
  // A.3 erratum: the matrix printed as J^T is J (rows x, y).
  d.J << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12;
  d.Jdot << -l1 * c1 * w1 - l2 * c12 * w12, -l2 * c12 * w12, -l1 * s1 * w1 - l2 * s12 * w12, -l2 * s12 * w12;
}

void Elbow2::compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const {
  compute_kinematics(d, q, qdot);
  const double c2 = std::cos(q[1]), s2 = std::sin(q[1]);
  // Unit terms of Theta_1..3 (A.3 with M_12 = Theta_3 + Theta_2 cos q_2 and C_21 from the
  // erratum): M = [[T1 + 2 T2 c2, T3 + T2 c2], [T3 + T2 c2, T3]].
  Eigen::Matrix2d mb[3], cb[3];
  for (auto& m : mb) m.setZero();
  for (auto& c : cb) c.setZero();
  mb[0](0, 0) = 1.0;
  mb[1] << 2.0 * c2, c2, c2, 0.0;
  cb[1] << -s2 * qdot[1], -s2 * (qdot[0] + qdot[1]), s2 * qdot[0], 0.0;
  mb[2] << 0.0, 1.0, 1.0, 1.0;
  if (p_.theta_set == Elbow2Params::ThetaSet::Minimal) {
    for (std::size_t j = 0; j < 3; ++j) {
      s.M[j] = mb[j];
      s.C[j] = cb[j];
      s.G[j].setZero();
    }
    return;
  }
  const auto dp = minimal_from_physical();
  for (std::size_t k = 0; k < 4; ++k) {
    s.M[k].setZero();
    s.C[k].setZero();
    s.G[k].setZero();
    for (std::size_t j = 0; j < 3; ++j) {
      if (dp[k][j] == 0.0) continue;
      s.M[k] += dp[k][j] * mb[j];
      s.C[k] += dp[k][j] * cb[j];
    }
  }
}

double Elbow2::potential_energy(const VecQ&) const { return 0.0; }  // horizontal plane

void Elbow2::body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const {
  MatXQ unused;
  body_point_rate(q, VecQ::Zero(2), body, s, p, Jp, unused);
}

void Elbow2::body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                             MatXQ& Jpdot) const {
  const double l1 = p_.length[0], l2 = p_.length[1];
  const double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  const double c12 = std::cos(q[0] + q[1]), s12 = std::sin(q[0] + q[1]);
  const double w1 = qdot[0], w12 = qdot[0] + qdot[1];
  p.resize(2);
  Jp.setZero(2, 2);
  Jpdot.setZero(2, 2);
  if (body <= 0) {
    p << s * l1 * c1, s * l1 * s1;
    Jp(0, 0) = -s * l1 * s1;
    Jp(1, 0) = s * l1 * c1;
    Jpdot(0, 0) = -s * l1 * c1 * w1;
    Jpdot(1, 0) = -s * l1 * s1 * w1;
    return;
  }
  const double m2 = s * l2;
  p << l1 * c1 + m2 * c12, l1 * s1 + m2 * s12;
  Jp << -l1 * s1 - m2 * s12, -m2 * s12, l1 * c1 + m2 * c12, m2 * c12;
  Jpdot << -l1 * c1 * w1 - m2 * c12 * w12, -m2 * c12 * w12, -l1 * s1 * w1 - m2 * s12 * w12, -m2 * s12 * w12;
}

}  // namespace teleop::model
