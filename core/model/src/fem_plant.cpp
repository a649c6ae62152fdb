#include "teleop/model/fem_plant.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "planar_chain.hpp"
#include "teleop/model/point_terms.hpp"

namespace teleop::model {
namespace {
using planar::Vec2;

int dof_of(const FemPlantParams& p) {
  const auto n = p.segments.size();
  if (n < 1 || p.links_per_segment < 1 ||
      n * static_cast<std::size_t>(p.links_per_segment) > static_cast<std::size_t>(kMaxDof)) {
    throw std::invalid_argument("fem_plant: need 1.. segments with segments x links_per_segment <= 36");
  }
  if (n + 2 > static_cast<std::size_t>(kMaxParams)) throw std::invalid_argument("fem_plant: too many segments");
  for (const auto& s : p.segments) {
    if (!(s.length > 0.0) || s.mass < 0.0) throw std::invalid_argument("fem_plant: length > 0 and mass >= 0");
  }
  if (p.joint_stiffness < 0.0 || p.joint_damping < 0.0) {
    throw std::invalid_argument("fem_plant: joint stiffness and damping must be >= 0");
  }
  return static_cast<int>(n) * p.links_per_segment;
}

std::vector<std::string> names(std::size_t n) {
  std::vector<std::string> v;
  for (std::size_t i = 0; i < n; ++i) v.push_back("m_" + std::to_string(i + 1));
  v.emplace_back("k_joint");
  v.emplace_back("d_joint");
  return v;
}

std::vector<ParamKind> kinds(std::size_t n) {
  std::vector<ParamKind> k(n, ParamKind::Inertial);
  k.push_back(ParamKind::Stiffness);
  k.push_back(ParamKind::Damping);
  return k;
}

VecP theta(const FemPlantParams& p) {
  const int n = static_cast<int>(p.segments.size());
  VecP t(n + 2);
  for (int i = 0; i < n; ++i) t[i] = p.segments[static_cast<std::size_t>(i)].mass;
  t[n] = p.joint_stiffness;
  t[n + 1] = p.joint_damping;
  return t;
}
}  // namespace

// Joint origins o_0..o_nl with velocities; link l spans o_l -> o_{l+1} at absolute angle gamma_l.
struct FemPlant::Chain {
  std::array<Vec2, kMaxDof + 1> o, od;
  std::array<double, kMaxDof> gamma, gammad;
};

FemPlant::FemPlant(std::string name, const FemPlantParams& p)
    : BasisModel(std::move(name), dof_of(p), 2, static_cast<int>(p.segments.size()), names(p.segments.size()),
                 kinds(p.segments.size()), theta(p)),
      p_(p) {}

std::unique_ptr<Model> FemPlant::with_params(const VecP& t) const {
  if (t.size() != num_params()) {
    throw std::invalid_argument("fem_plant: wrong Theta size: expected " + std::to_string(num_params()) + ", got " +
                                std::to_string(t.size()));
  }
  FemPlantParams p = p_;
  const int n = num_segments();
  for (int i = 0; i < n; ++i) p.segments[static_cast<std::size_t>(i)].mass = t[i];
  p.joint_stiffness = t[n];
  p.joint_damping = t[n + 1];
  return std::make_unique<FemPlant>(std::string(name()), p);
}

void FemPlant::chain(const VecQ& q, const VecQ& qdot, Chain& c) const {
  const int nl = dof(), N = p_.links_per_segment;
  c.o[0] = p_.base_position;
  c.od[0].setZero();
  double g = p_.base_angle, gd = 0.0;
  for (int l = 0; l < nl; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    g += q[l];
    gd += qdot[l];
    c.gamma[ul] = g;
    c.gammad[ul] = gd;
    const double len = p_.segments[static_cast<std::size_t>(l / N)].length / N;
    const Vec2 r(len * std::sin(g), len * std::cos(g));
    c.o[ul + 1] = c.o[ul] + r;
    c.od[ul + 1] = c.od[ul] + gd * planar::S(r);
  }
}

void FemPlant::compute_kinematics(Data& d, const VecQ& q, const VecQ& qdot) const {
  if (kinematics_from_shared_bases(d, q, qdot)) return;
  Chain c;
  chain(q, qdot, c);
  const int nl = dof();
  const auto un = static_cast<std::size_t>(nl);
  d.h = c.o[un];
  for (int k = 0; k < nl; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    d.J.col(k) = planar::S(c.o[un] - c.o[uk]);
    d.Jdot.col(k) = planar::S(c.od[un] - c.od[uk]);
  }
}

void FemPlant::compute_bases(Data& d, BasisScratch& s, const VecQ& q, const VecQ& qdot) const {
  Chain c;
  chain(q, qdot, c);
  const int nl = dof(), N = p_.links_per_segment, n = num_segments();
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    s.M[ui].setZero();
    s.C[ui].setZero();
    s.G[ui].setZero();
  }
  PointColumns<2> j, jd;
  for (int l = 0; l < nl; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    const int seg = l / N;
    const auto us = static_cast<std::size_t>(seg);
    const double w = 1.0 / N;  // link mass per unit segment mass
    const double len = p_.segments[us].length / N;
    const Vec2 com = 0.5 * (c.o[ul] + c.o[ul + 1]), comd = 0.5 * (c.od[ul] + c.od[ul + 1]);
    for (int k = 0; k <= l; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      j[uk] = planar::S(com - c.o[uk]);
      jd[uk] = planar::S(comd - c.od[uk]);
    }
    add_point_terms<2>(s.M[us], s.C[us], j, jd, l + 1, w);
    add_gravity_terms<2>(s.G[us], j, l + 1, w, p_.gravity);
    // Rod inertia m len^2/12 about its COM: d gamma_l / dq = [1 .. 1 (0..l), 0 ..], no C term.
    const double inertia = w * len * len / 12.0;
    s.M[us].topLeftCorner(l + 1, l + 1).array() += inertia;
  }
  const auto un = static_cast<std::size_t>(nl);
  d.h = c.o[un];
  for (int k = 0; k < nl; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    d.J.col(k) = planar::S(c.o[un] - c.o[uk]);
    d.Jdot.col(k) = planar::S(c.od[un] - c.od[uk]);
  }
  VecQ& kq = s.Kq[static_cast<std::size_t>(n)];
  kq = q.head(nl);
  VecQ& bd = s.Bd[static_cast<std::size_t>(n + 1)];
  bd.setOnes(nl);
}

double FemPlant::potential_energy(const VecQ& q) const {
  const int nl = dof(), N = p_.links_per_segment;
  Chain c;
  chain(q, VecQ::Zero(nl), c);
  double P = 0.5 * p_.joint_stiffness * q.head(nl).squaredNorm();
  for (int l = 0; l < nl; ++l) {
    const auto ul = static_cast<std::size_t>(l);
    const double m = p_.segments[static_cast<std::size_t>(l / N)].mass / N;
    P -= m * p_.gravity.dot(0.5 * (c.o[ul] + c.o[ul + 1]));
  }
  return P;
}

void FemPlant::body_point(const VecQ& q, int body, double s, VecX& p, MatXQ& Jp) const {
  MatXQ unused;
  body_point_rate(q, VecQ::Zero(q.size()), body, s, p, Jp, unused);
}

void FemPlant::body_point_rate(const VecQ& q, const VecQ& qdot, int body, double s, VecX& p, MatXQ& Jp,
                               MatXQ& Jpdot) const {
  const int N = p_.links_per_segment, nl = dof();
  body = std::clamp(body, 0, num_segments() - 1);
  Chain c;
  chain(q, qdot, c);
  const double x = std::clamp(s, 0.0, 1.0) * N;
  const int within = std::min(static_cast<int>(std::floor(x)), N - 1);
  const int l = body * N + within;
  const auto ul = static_cast<std::size_t>(l);
  const double r = x - within;
  const Vec2 pt = c.o[ul] + r * (c.o[ul + 1] - c.o[ul]);
  const Vec2 ptd = c.od[ul] + r * (c.od[ul + 1] - c.od[ul]);
  p = pt;
  Jp.setZero(2, nl);
  Jpdot.setZero(2, nl);
  for (int k = 0; k <= l; ++k) {
    Jp.col(k) = planar::S(pt - c.o[static_cast<std::size_t>(k)]);
    Jpdot.col(k) = planar::S(ptd - c.od[static_cast<std::size_t>(k)]);
  }
}

Eigen::MatrixXd FemPlant::transmission_matrix() const {
  const int n = num_segments(), N = p_.links_per_segment;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n * N, n);
  for (int i = 0; i < n; ++i) A.block(i * N, i, N, 1).setOnes();
  return A;
}

void FemPlant::to_curvatures(const VecQ& q_sim, VecQ& q_s) const {
  const int n = num_segments(), N = p_.links_per_segment;
  q_s.resize(n);
  for (int i = 0; i < n; ++i) q_s[i] = q_sim.segment(i * N, N).sum();
}

void FemPlant::to_joint_torques(const VecQ& tau_s, VecQ& tau_sim) const {
  const int n = num_segments(), N = p_.links_per_segment;
  tau_sim.resize(n * N);
  for (int i = 0; i < n; ++i) tau_sim.segment(i * N, N).setConstant(tau_s[i]);
}

void FemPlant::from_curvatures(const VecQ& q_s, VecQ& q_sim) const {
  const int n = num_segments(), N = p_.links_per_segment;
  q_sim.resize(n * N);
  for (int i = 0; i < n; ++i) q_sim.segment(i * N, N).setConstant(q_s[i] / N);
}

}  // namespace teleop::model
