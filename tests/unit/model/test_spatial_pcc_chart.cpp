// The bend-vector chart of the spatial PCC robot (spatial2_sim_cv): the same physics as the
// (theta, phi) chart through the chart map away from straight, and exact, smooth and well
// conditioned at and across straight, where (theta, phi) is singular.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "model_test_util.hpp"
#include "teleop/model/pcc_chart.hpp"
#include "teleop/model/quadrature.hpp"
#include "teleop/model/rotation_series.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop::model;
using namespace teleop::model::test;
using std::numbers::pi;

namespace {

// One physical state in both charts, with the chart map's Jacobians:
// qdot_cv = P qdot_tp (P = d(u, v)/d(theta, phi)), T = P^-1, Pdot = d/dt P.
struct Pair {
  Eigen::VectorXd q_tp, qd_tp, q_cv, qd_cv;
  Eigen::MatrixXd P, T, Pdot;
};

Pair random_pair(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> th(0.05, 3.0), ph(-pi, pi), r(-1.0, 1.0);
  Pair p;
  p.q_tp.resize(n);
  p.qd_tp.resize(n);
  for (int i = 0; i < n; i += 2) {
    p.q_tp[i] = th(rng);
    p.q_tp[i + 1] = ph(rng);
    p.qd_tp[i] = r(rng);
    p.qd_tp[i + 1] = r(rng);
  }
  VecQ qc, qdc;
  bend_vector_state(VecQ(p.q_tp), VecQ(p.qd_tp), qc, qdc);
  p.q_cv = qc;
  p.qd_cv = qdc;
  p.P = Eigen::MatrixXd::Zero(n, n);
  p.Pdot = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; i += 2) {
    const double t = p.q_tp[i], f = p.q_tp[i + 1], td = p.qd_tp[i], fd = p.qd_tp[i + 1];
    const double c = std::cos(f), s = std::sin(f);
    p.P.block<2, 2>(i, i) = bend_vector_jacobian(t, f);
    p.Pdot.block<2, 2>(i, i) << -s * fd, -td * s - t * c * fd, c * fd, td * c - t * s * fd;
  }
  p.T = p.P.inverse();
  return p;
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / (1.0 + b.norm()); }

double min_eig(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff();
}

class BendVectorChart : public ::testing::Test {
 protected:
  std::unique_ptr<Model> tp = make_preset("spatial2_sim");
  std::unique_ptr<Model> cv = make_preset("spatial2_sim_cv");
  std::mt19937 rng{11};
};

TEST_F(BendVectorChart, SameRobotAndThetaAsTheBendAngleChart) {
  EXPECT_EQ(cv->dof(), 4);
  EXPECT_EQ(Eigen::VectorXd(cv->params()), Eigen::VectorXd(tp->params()));
  for (int j = 0; j < cv->num_params(); ++j) EXPECT_EQ(cv->param_names()[j], tp->param_names()[j]);
  ASSERT_TRUE(preset_nominal_theta("spatial2_sim_cv"));
  EXPECT_EQ(Eigen::VectorXd(*preset_nominal_theta("spatial2_sim_cv")),
            Eigen::VectorXd(*preset_nominal_theta("spatial2_sim")));
  EXPECT_EQ(dynamic_cast<const SpatialPcc&>(*cv).chart(), PccChart::kBendVector);
  EXPECT_EQ(dynamic_cast<const SpatialPcc&>(*tp).chart(), PccChart::kBendAngle);
  EXPECT_EQ(dynamic_cast<const SpatialPcc&>(*cv->with_params(cv->params())).chart(), PccChart::kBendVector);
}

// Kinematics, inertia, gravity, energies and generalized forces agree through the chart map
// at random bent states (theta in [0.05, 3], any phi): J_cv = J_tp T, M_cv = T^T M_tp T,
// G_cv = T^T G_tp, and K q, B qdot as generalized forces T^T (.) with equal power.
TEST_F(BendVectorChart, SamePhysicsThroughTheChartMapAwayFromStraight) {
  for (int k = 0; k < 60; ++k) {
    const Pair p = random_pair(4, rng);
    const auto a = evaluate(*tp, p.q_tp, p.qd_tp), b = evaluate(*cv, p.q_cv, p.qd_cv);
    EXPECT_LT((b.h - a.h).norm(), 1e-12) << k;
    EXPECT_LT(rel(b.J, a.J * p.T), 1e-11) << k;
    EXPECT_LT(rel(b.M, p.T.transpose() * a.M * p.T), 1e-10) << k;
    EXPECT_LT(rel(b.G, p.T.transpose() * a.G), 1e-10) << k;
    EXPECT_LT(rel(b.Kq, p.T.transpose() * a.Kq), 1e-12) << k;
    EXPECT_LT(rel(b.Bqdot, p.T.transpose() * a.Bqdot), 1e-12) << k;
    const double ke_tp = 0.5 * p.qd_tp.dot(a.M * p.qd_tp), ke_cv = 0.5 * p.qd_cv.dot(b.M * p.qd_cv);
    EXPECT_NEAR(ke_cv, ke_tp, 1e-11 * (1.0 + ke_tp)) << k;
    EXPECT_NEAR(cv->potential_energy(VecQ(p.q_cv)), tp->potential_energy(VecQ(p.q_tp)), 1e-11) << k;
    EXPECT_NEAR(p.qd_cv.dot(b.Kq), p.qd_tp.dot(a.Kq), 1e-12) << k;        // elastic power
    EXPECT_NEAR(p.qd_cv.dot(b.Bqdot), p.qd_tp.dot(a.Bqdot), 1e-12) << k;  // dissipation
    // Tip velocity and the velocity-dependent part of the tip acceleration:
    // Jdot_tp qdot_tp = J_cv Pdot qdot_tp + Jdot_cv qdot_cv.
    EXPECT_LT((b.J * p.qd_cv - a.J * p.qd_tp).norm(), 1e-11) << k;
    const Eigen::VectorXd acc_tp = a.Jdot * p.qd_tp, acc_cv = b.J * (p.Pdot * p.qd_tp) + b.Jdot * p.qd_cv;
    EXPECT_LT((acc_cv - acc_tp).norm(), 1e-10 * (1.0 + acc_tp.norm())) << k;
  }
}

// The equations of motion are covariant: with tau_cv = T^T tau_tp (equal power), the
// accelerations of the two charts describe one motion, qddot_cv = P qddot_tp + Pdot qdot_tp,
// and give the same tip acceleration. This pins C qdot (with M, G, K, B) in the new chart.
TEST_F(BendVectorChart, EquationsOfMotionGiveTheSameAcceleration) {
  std::uniform_real_distribution<double> r(-2.0, 2.0);
  for (int k = 0; k < 40; ++k) {
    const Pair p = random_pair(4, rng);
    const auto a = evaluate(*tp, p.q_tp, p.qd_tp), b = evaluate(*cv, p.q_cv, p.qd_cv);
    Eigen::VectorXd tau_tp(4);
    for (int i = 0; i < 4; ++i) tau_tp[i] = r(rng);
    const Eigen::VectorXd tau_cv = p.T.transpose() * tau_tp;
    const Eigen::VectorXd qdd_tp = a.M.ldlt().solve(tau_tp - (a.C + a.B) * p.qd_tp - a.Kq - a.G);
    const Eigen::VectorXd qdd_cv = b.M.ldlt().solve(tau_cv - (b.C + b.B) * p.qd_cv - b.Kq - b.G);
    const Eigen::VectorXd expect = p.P * qdd_tp + p.Pdot * p.qd_tp;
    EXPECT_LT((qdd_cv - expect).norm(), 1e-8 * (1.0 + expect.norm())) << k;
    const Eigen::VectorXd tip_tp = a.J * qdd_tp + a.Jdot * p.qd_tp, tip_cv = b.J * qdd_cv + b.Jdot * p.qd_cv;
    EXPECT_LT((tip_cv - tip_tp).norm(), 1e-8 * (1.0 + tip_tp.norm())) << k;
  }
}

TEST_F(BendVectorChart, StiffnessAndDampingAreIsotropic) {
  Eigen::VectorXd q(4), qd(4);
  q << 0.3, -0.2, 0.0, 0.5;
  qd << 0.1, 0.7, -0.4, 0.2;
  const auto e = evaluate(*cv, q, qd);
  EXPECT_LT((e.Kq - 0.4 * q).norm(), 1e-15);                                // K_i = k I
  EXPECT_LT((e.B - 0.25 * Eigen::MatrixXd::Identity(4, 4)).norm(), 1e-15);  // B_i = beta I
  EXPECT_LT((e.Bqdot - 0.25 * qd).norm(), 1e-15);
  // Elastic energy k theta^2 / 2 at straight gravity-free: the potential is P_g + k |q|^2 / 2.
  auto p = spatial2_sim_cv_params();
  p.gravity.setZero();
  const SpatialPcc flat("flat", p);
  EXPECT_NEAR(flat.potential_energy(VecQ(q)), 0.5 * 0.4 * q.squaredNorm(), 1e-15);
}

// Every output is finite at exactly straight, and theta = 1e-8 matches it closely.
TEST_F(BendVectorChart, ExactAtStraight) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(4);
  Eigen::VectorXd qd(4), tiny(4);
  qd << 0.4, -0.2, 0.9, 0.5;
  tiny << 1e-8, -0.5e-8, -1e-8, 0.7e-8;
  const auto a = evaluate(*cv, zero, qd), b = evaluate(*cv, tiny, qd);
  for (const auto* m : {&a.M, &a.C, &a.J, &a.Jdot, &a.B, &a.Y}) ASSERT_TRUE(m->allFinite());
  for (const auto* v : {&a.h, &a.G, &a.Kq, &a.Bqdot}) ASSERT_TRUE(v->allFinite());
  EXPECT_LT((a.h - Eigen::Vector3d(0, 0, -2)).norm(), 1e-15);
  EXPECT_LT((a.M - b.M).norm(), 1e-7);
  EXPECT_LT((a.C - b.C).norm(), 1e-7);
  EXPECT_LT((a.G - b.G).norm(), 1e-6);
  EXPECT_LT((a.h - b.h).norm(), 1e-7);
  EXPECT_LT((a.J - b.J).norm(), 1e-7);
  EXPECT_LT((a.Jdot - b.Jdot).norm(), 1e-7);
  // Straight, the tip J has rank 2 in every chart (its axial velocity is of second order);
  // in (theta, phi) only the theta columns are left, rank 1 when the planes agree.
  EXPECT_GT(Eigen::JacobiSVD<Eigen::MatrixXd>(a.J).singularValues()[1], 1.5);
  EXPECT_LT(Eigen::JacobiSVD<Eigen::MatrixXd>(a.J).singularValues()[2], 1e-12);
  Eigen::VectorXd same_plane(4);
  same_plane << 0.0, 0.3, 0.0, 0.3;
  EXPECT_LT(Eigen::JacobiSVD<Eigen::MatrixXd>(evaluate(*tp, same_plane, qd).J).singularValues()[1], 1e-12);
  const double lmin = min_eig(a.M);
  std::printf("spatial2_sim_cv: smallest eigenvalue of M at straight = %.6g kg m^2\n", lmin);
  EXPECT_NEAR(lmin, 0.0114, 0.0005);
}

// Through straight along a line q(tau) = tau dq (both segments cross theta = 0 at tau = 0):
// third differences of every output stay at rounding level, so no derivative jumps there
// (a kink, |theta|-like, would leave step * jump, ~1e-4 * jump); nothing is NaN, and the
// smallest eigenvalue of M does not dip.
TEST_F(BendVectorChart, SmoothAcrossStraight) {
  Eigen::VectorXd dq(4), qd(4);
  dq << 1e-3, -4e-4, -7e-4, 1e-3;
  qd << 0.3, 0.8, -0.5, 0.2;
  const int N = 20;  // tau = k / N, k = -N..N: a step of 0.05 dq (8e-5 rad)
  std::vector<Eval> ev;
  for (int k = -N; k <= N; ++k) ev.push_back(evaluate(*cv, (static_cast<double>(k) / N) * dq, qd));
  using Get = Eigen::MatrixXd (*)(const Eval&);
  const Get outputs[] = {
      [](const Eval& e) { return Eigen::MatrixXd(e.M); }, [](const Eval& e) { return Eigen::MatrixXd(e.C); },
      [](const Eval& e) { return Eigen::MatrixXd(e.J); }, [](const Eval& e) { return Eigen::MatrixXd(e.Jdot); },
      [](const Eval& e) { return Eigen::MatrixXd(e.G); }, [](const Eval& e) { return Eigen::MatrixXd(e.h); }};
  double worst = 0.0;
  for (const Get get : outputs) {
    for (std::size_t k = 1; k + 2 < ev.size(); ++k) {
      const Eigen::MatrixXd a = get(ev[k - 1]), b = get(ev[k]), c = get(ev[k + 1]), d = get(ev[k + 2]);
      ASSERT_TRUE(b.allFinite() && c.allFinite());
      worst = std::max(worst, (d - 3.0 * c + 3.0 * b - a).norm() / (1.0 + b.norm()));
    }
  }
  std::printf("largest third difference across straight: %.3g\n", worst);
  EXPECT_LT(worst, 1e-10);
  for (const auto& e : ev) EXPECT_GT(min_eig(e.M), 0.011);
}

// Derivatives at exactly straight against central differences: J = dh/dq, Jdot = d/dt J,
// Mdot - 2C skew, C qdot from the Lagrangian, G + K q = dP/dq.
TEST_F(BendVectorChart, DerivativesAtStraightMatchFiniteDifferences) {
  const int n = 4;
  Eigen::VectorXd qd(4);
  qd << 0.4, -0.2, 0.9, 0.5;
  for (const Eigen::VectorXd& q : {Eigen::VectorXd(Eigen::VectorXd::Zero(4)),
                                   Eigen::VectorXd((Eigen::VectorXd(4) << 1e-8, 0.0, 0.0, -1e-8).finished()),
                                   Eigen::VectorXd((Eigen::VectorXd(4) << 0.0, 0.0, 0.6, -0.3).finished())}) {
    const double h = 1e-6;
    const auto e = evaluate(*cv, q, qd);
    Eigen::MatrixXd fdJ(3, n);
    Eigen::VectorXd dT(n), grad(n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
      dq[i] = h;
      const auto ep = evaluate(*cv, q + dq, qd), em = evaluate(*cv, q - dq, qd);
      fdJ.col(i) = (ep.h - em.h) / (2 * h);
      dT[i] = 0.5 * (qd.dot(ep.M * qd) - qd.dot(em.M * qd)) / (2 * h);
      grad[i] = (cv->potential_energy(VecQ(q + dq)) - cv->potential_energy(VecQ(q - dq))) / (2 * h);
    }
    EXPECT_LT(rel(e.J, fdJ), 1e-8) << q.transpose();
    const auto ep = evaluate(*cv, q + h * qd, qd), em = evaluate(*cv, q - h * qd, qd);
    const Eigen::MatrixXd Jdot = (ep.J - em.J) / (2 * h), Mdot = (ep.M - em.M) / (2 * h);
    EXPECT_LT(rel(e.Jdot, Jdot), 1e-8) << q.transpose();
    const Eigen::MatrixXd N = Mdot - 2 * e.C;
    EXPECT_LT((N + N.transpose()).norm(), 1e-7 * (1.0 + Mdot.norm())) << q.transpose();
    const Eigen::VectorXd lagrange = Mdot * qd - dT;
    EXPECT_LT((e.C * qd - lagrange).norm(), 1e-7 * (1.0 + lagrange.norm())) << q.transpose();
    EXPECT_LT((grad - e.G - e.Kq).norm(), 1e-7 * (1.0 + e.G.norm())) << q.transpose();
  }
}

// Independent of the model's formulas: the point P = T_base H_1 ... H_s^i [r cos b, r sin b, 0, 1]
// with H's rotation the rotation by s (-v, u, 0) (Eigen's AngleAxis) and its translation
// L int_0^s R(sigma) e_z dsigma by quadrature; M and G from the triple integral with
// finite-difference Jacobians, at straight and near it.
Eigen::Matrix4d h_bend_vector(double u, double v, double s, double L) {
  auto rot = [&](double sigma) {
    const Eigen::Vector3d phi = sigma * Eigen::Vector3d(-v, u, 0.0);
    const double a = phi.norm();
    return a > 0 ? Eigen::Matrix3d(Eigen::AngleAxisd(a, phi / a)) : Eigen::Matrix3d::Identity();
  };
  const auto g = gauss_legendre_01(20);
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < g.nodes.size(); ++k) t += s * g.weights[k] * rot(s * g.nodes[k]).col(2);
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() = rot(s);
  H.topRightCorner<3, 1>() = L * t;
  return H;
}

Eigen::Vector3d point_cv(const SpatialPccParams& p, const Eigen::VectorXd& q, int i, double s, double d, double b) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(p.phi_base, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(p.alpha_base, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  T.topRightCorner<3, 1>() = p.base_position;
  for (int k = 0; k < i; ++k) T = T * h_bend_vector(q[2 * k], q[2 * k + 1], 1.0, p.segments[k].length);
  T = T * h_bend_vector(q[2 * i], q[2 * i + 1], s, p.segments[i].length);
  const double r = d * p.segments[i].diameter / 2.0;
  return (T * Eigen::Vector4d(r * std::cos(b), r * std::sin(b), 0.0, 1.0)).head<3>();
}

TEST(BendVectorDefinition, InertiaAndGravityMatchTheTripleIntegralAtAndNearStraight) {
  auto p = spatial2_sim_cv_params();
  p.segments[1].diameter = 0.3;  // make the cross-section term visible
  p.segments[1].mass = 1.7;
  const SpatialPcc model("s", p);
  const int n = 4;
  const auto gs = gauss_legendre_01(16);
  const auto gd = gauss_legendre_01(4);
  const int nb = 8;
  for (const Eigen::VectorXd& q : {Eigen::VectorXd(Eigen::VectorXd::Zero(4)),
                                   Eigen::VectorXd((Eigen::VectorXd(4) << 1e-3, -2e-3, 0.0, 4e-4).finished()),
                                   Eigen::VectorXd((Eigen::VectorXd(4) << 0.6, -0.3, -1.1, 0.9).finished())}) {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd G = Eigen::VectorXd::Zero(n);
    const double h = 1e-6;
    for (int i = 0; i < 2; ++i) {
      for (std::size_t ks = 0; ks < gs.nodes.size(); ++ks) {
        for (std::size_t kd = 0; kd < gd.nodes.size(); ++kd) {
          for (int kb = 0; kb < nb; ++kb) {
            const double s = gs.nodes[ks], d = gd.nodes[kd], b = 2 * pi * kb / nb;
            const double w = gs.weights[ks] * gd.weights[kd] * (2 * pi / nb) * p.segments[i].mass * d / pi;
            Eigen::MatrixXd Jp(3, n);
            for (int a = 0; a < n; ++a) {
              Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
              dq[a] = h;
              Jp.col(a) = (point_cv(p, q + dq, i, s, d, b) - point_cv(p, q - dq, i, s, d, b)) / (2 * h);
            }
            M += w * Jp.transpose() * Jp;
            G -= w * Jp.transpose() * p.gravity;
          }
        }
      }
    }
    const auto e = evaluate(model, q, q);
    EXPECT_LT((e.M - M).norm(), 1e-7 * M.norm()) << q.transpose();
    EXPECT_LT((e.G - G).norm(), 1e-7 * (1.0 + G.norm())) << q.transpose();
    EXPECT_LT((e.h - point_cv(p, q, 1, 1.0, 0.0, 0.0)).norm(), 1e-13) << q.transpose();
  }
}

// The smallest eigenvalue of M with both segments bent by theta (the bending planes fixed):
// (theta, phi) loses the phi inertia like theta^2, the bend vector keeps it.
TEST_F(BendVectorChart, SmallestInertiaEigenvalueAlongAThetaSweep) {
  const double ph1 = 0.4, ph2 = -1.1;
  std::printf("%8s %14s %14s\n", "theta", "lmin(th,phi)", "lmin(bend vec)");
  double tp_01 = 0, tp_005 = 0, cv_worst = 1e9;
  for (double th : {0.0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0}) {
    Eigen::VectorXd q_tp(4), zero = Eigen::VectorXd::Zero(4);
    q_tp << th, ph1, th, ph2;
    VecQ qc, qdc;
    bend_vector_state(VecQ(q_tp), VecQ(zero), qc, qdc);
    const double l_tp = min_eig(evaluate(*tp, q_tp, zero).M);
    const double l_cv = min_eig(evaluate(*cv, Eigen::VectorXd(qc), zero).M);
    std::printf("%8.3f %14.4e %14.4e\n", th, l_tp, l_cv);
    EXPECT_GT(l_cv, 5e-3) << th;
    cv_worst = std::min(cv_worst, l_cv);
    if (th == 0.1) tp_01 = l_tp;
    if (th == 0.05) tp_005 = l_tp;
    if (th == 0.0) {
      EXPECT_LT(l_tp, 1e-12);
    }
  }
  // Halving theta quarters the (theta, phi) eigenvalue near straight.
  EXPECT_NEAR(tp_005 / tp_01, 0.25, 0.02);
  EXPECT_LT(tp_01, 2e-4);
  std::printf("bend vector worst over the sweep: %.4e kg m^2\n", cv_worst);
  // Also over random bending planes, theta in [0, 1] per segment.
  std::uniform_real_distribution<double> th(0.0, 1.0), ph(-pi, pi);
  double worst = 1e9;
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd q_tp(4), zero = Eigen::VectorXd::Zero(4);
    q_tp << th(rng), ph(rng), th(rng), ph(rng);
    VecQ qc, qdc;
    bend_vector_state(VecQ(q_tp), VecQ(zero), qc, qdc);
    worst = std::min(worst, min_eig(evaluate(*cv, Eigen::VectorXd(qc), zero).M));
  }
  std::printf("bend vector worst over 200 random states, theta_i in [0, 1]: %.4e kg m^2\n", worst);
  EXPECT_GT(worst, 5e-3);
}

TEST_F(BendVectorChart, RegressorExactAtAndNearStraight) {
  std::uniform_real_distribution<double> r(-1.0, 1.0);
  for (double scale : {0.0, 1e-9, 1e-4, 0.3}) {
    Eigen::VectorXd q(4), qd(4), v(4), a(4);
    for (int i = 0; i < 4; ++i) {
      q[i] = scale * r(rng);
      qd[i] = r(rng);
      v[i] = r(rng);
      a[i] = r(rng);
    }
    const auto e = evaluate(*cv, q, qd, &v, &a);
    const Eigen::VectorXd rhs = e.M * a + (e.C + e.B) * v + e.Kq + e.G;
    EXPECT_LT((e.Y * Eigen::VectorXd(cv->params()) - rhs).norm(), 1e-12 * (1.0 + rhs.norm())) << scale;
  }
}

TEST_F(BendVectorChart, BodyPointAndRateMatchFiniteDifferencesAtStraight) {
  const int n = 4;
  const double h = 1e-6;
  VecQ qd(4);
  qd << 0.4, -0.2, 0.9, 0.5;
  for (const VecQ& q : {VecQ(VecQ::Zero(4)), VecQ((VecQ(4) << 2e-9, -1e-9, 0.0, 0.0).finished())}) {
    for (int body = 0; body < 2; ++body) {
      for (double s : {0.0, 0.37, 1.0}) {
        VecX p;
        MatXQ jp, jpd, jpp, jpm;
        cv->body_point_rate(q, qd, body, s, p, jp, jpd);
        Eigen::MatrixXd fd(3, n);
        for (int i = 0; i < n; ++i) {
          VecQ qp = q, qm = q;
          qp[i] += h;
          qm[i] -= h;
          VecX pp, pm;
          MatXQ dummy;
          cv->body_point(qp, body, s, pp, dummy);
          cv->body_point(qm, body, s, pm, dummy);
          fd.col(i) = (pp - pm) / (2 * h);
        }
        EXPECT_LT((fd - Eigen::MatrixXd(jp)).norm(), 1e-8 * (1.0 + fd.norm())) << body << " " << s;
        VecX p0;
        cv->body_point(q + h * qd, body, s, p0, jpp);
        cv->body_point(q - h * qd, body, s, p0, jpm);
        const Eigen::MatrixXd fdd = (jpp - jpm) / (2 * h);
        EXPECT_LT((fdd - Eigen::MatrixXd(jpd)).norm(), 1e-8 * (1.0 + fdd.norm())) << body << " " << s;
      }
    }
  }
}

TEST_F(BendVectorChart, EvaluationAtStraightAllocatesNothing) {
  Data d = cv->make_data();
  const VecQ q = VecQ::Zero(4), qd = VecQ::Constant(4, 0.3), v = VecQ::Constant(4, -0.2), a = VecQ::Constant(4, 1.0);
  VecX p;
  MatXQ jp, jpd;
  teleop::testing::AllocationScope scope;
  for (int k = 0; k < 3; ++k) {
    cv->compute_kinematics(d, q, qd);
    cv->compute_dynamics(d, q, qd);
    cv->compute_regressor(d, q, qd, v, a);
    cv->body_point(q, 1, 0.5, p, jp);
    cv->body_point_rate(q, qd, 1, 0.5, p, jp, jpd);
    (void)cv->potential_energy(q);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(d.M.allFinite());
}

// Two bend-vector models with different Theta share one evaluation and still give bitwise
// the results of fresh ones, also at straight; a bend-angle model does not share with them.
TEST_F(BendVectorChart, SharedBasesAcrossThetaAreBitwiseFresh) {
  auto* truth = dynamic_cast<BasisModel*>(cv.get());
  ASSERT_NE(truth, nullptr);
  auto other_owner = cv->with_params(1.3 * cv->params());
  auto* other = dynamic_cast<BasisModel*>(other_owner.get());
  const auto fresh = cv->with_params(1.3 * cv->params());
  ASSERT_TRUE(share_bases(*truth, *other));
  EXPECT_FALSE(share_bases(*truth, *dynamic_cast<BasisModel*>(tp.get())));
  Data dt = truth->make_data(), d_o = other->make_data(), df = fresh->make_data();
  for (const VecQ& q : {VecQ(VecQ::Zero(4)), VecQ((VecQ(4) << 0.3, -0.1, 1e-9, 0.0).finished())}) {
    const VecQ qd = VecQ::Constant(4, 0.2), v = VecQ::Constant(4, 0.1), a = VecQ::Constant(4, -0.3);
    truth->compute_dynamics(dt, q, qd);
    other->compute_regressor(d_o, q, qd, v, a);
    fresh->compute_regressor(df, q, qd, v, a);
    EXPECT_TRUE(d_o.M == df.M && d_o.C == df.C && d_o.G == df.G && d_o.Y == df.Y && d_o.B == df.B);
    EXPECT_TRUE(d_o.Kq == df.Kq && d_o.h == df.h && d_o.J == df.J && d_o.Jdot == df.Jdot);
  }
}

// Undamped and unforced under gravity, a motion that passes through straight conserves T + P
// (RK4 at 0.5 ms for 1 s): nothing in the chart is singular along the way.
TEST_F(BendVectorChart, EnergyConservedThroughStraight) {
  auto p = spatial2_sim_cv_params();
  p.segments[0].stiffness = p.segments[1].stiffness = 0.4;
  p.segments[0].damping = p.segments[1].damping = 0.0;
  const SpatialPcc m("undamped", p);
  Data d = m.make_data();
  auto accel = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    m.compute_dynamics(d, VecQ(q), VecQ(qd));
    const Eigen::VectorXd rhs = -(Eigen::MatrixXd(d.C) * qd) - Eigen::VectorXd(d.G) - Eigen::VectorXd(d.Kq);
    return Eigen::VectorXd(Eigen::MatrixXd(d.M).ldlt().solve(rhs));
  };
  auto energy = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    m.compute_dynamics(d, VecQ(q), VecQ(qd));
    return 0.5 * qd.dot(Eigen::MatrixXd(d.M) * qd) + m.potential_energy(VecQ(q));
  };
  Eigen::VectorXd q(4), qd(4);
  q << 0.02, 0.0, -0.01, 0.01;
  qd << -0.5, 0.1, 0.4, 0.2;
  const double e0 = energy(q, qd), dt = 5e-4;
  bool crossed = false;
  double closest = 1e9;
  for (int k = 0; k < 2000; ++k) {
    const auto k1v = accel(q, qd);
    const Eigen::VectorXd k1q = qd, k2q = qd + 0.5 * dt * k1v;
    const auto k2v = accel(q + 0.5 * dt * k1q, k2q);
    const Eigen::VectorXd k3q = qd + 0.5 * dt * k2v;
    const auto k3v = accel(q + 0.5 * dt * k2q, k3q);
    const Eigen::VectorXd k4q = qd + dt * k3v;
    const auto k4v = accel(q + dt * k3q, k4q);
    const double u_before = q[0];
    q += dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
    qd += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    crossed = crossed || (u_before > 0) != (q[0] > 0);
    closest = std::min(closest, q.head<2>().norm());
    ASSERT_TRUE(q.allFinite() && qd.allFinite()) << k;
  }
  EXPECT_TRUE(crossed) << "segment 1 never crossed u = 0; the test would be vacuous";
  EXPECT_LT(closest, 5e-3);
  EXPECT_LT(std::abs(energy(q, qd) - e0), 1e-9 * (1.0 + std::abs(e0)));
}

// The chart conversions: round trips, the straight segment's phi hint, and theta < 0.
TEST(PccChartConversion, RoundTripsAndStraightSegments) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> th(1e-6, 3.0), ph(-pi, pi), r(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const SegmentState a{Eigen::Vector2d(th(rng), ph(rng)), Eigen::Vector2d(r(rng), r(rng))};
    const SegmentState b = bend_vector_from_angles(a);
    EXPECT_NEAR(b.q.norm(), a.q[0], 1e-15);
    EXPECT_LT((b.qdot - bend_vector_jacobian(a.q[0], a.q[1]) * a.qdot).norm(), 1e-15);
    const SegmentState back = bend_angles_from_vector(b, 0.0);
    EXPECT_NEAR(back.q[0], a.q[0], 1e-14);
    EXPECT_NEAR(std::remainder(back.q[1] - a.q[1], 2 * pi), 0.0, 1e-9);
    EXPECT_LT((back.qdot - a.qdot).norm(), 1e-9 * (1.0 + 1.0 / a.q[0]));
    const SegmentState again = bend_vector_from_angles(back);
    EXPECT_LT((again.q - b.q).norm(), 1e-15);
    EXPECT_LT((again.qdot - b.qdot).norm(), 1e-12);
  }
  // Straight: phi from the hint, thetadot the rate within the hinted plane.
  const SegmentState s = bend_angles_from_vector({Eigen::Vector2d::Zero(), Eigen::Vector2d(0.3, 0.4)}, pi / 2);
  EXPECT_EQ(s.q[0], 0.0);
  EXPECT_EQ(s.q[1], pi / 2);
  EXPECT_NEAR(s.qdot[0], 0.4, 1e-15);
  EXPECT_EQ(s.qdot[1], 0.0);
  // (-theta, phi) is (theta, phi + pi): theta comes back >= 0.
  const SegmentState neg =
      bend_angles_from_vector(bend_vector_from_angles({Eigen::Vector2d(-0.5, 0.2), Eigen::Vector2d::Zero()}), 0.0);
  EXPECT_NEAR(neg.q[0], 0.5, 1e-15);
  EXPECT_NEAR(std::remainder(neg.q[1] - (0.2 + pi), 2 * pi), 0.0, 1e-12);
  // Whole vectors, with the hints of a previous configuration.
  VecQ qa(4), qda(4), qv, qdv, qa2, qda2;
  qa << 0.7, -0.4, 0.0, 1.2;
  qda << 0.1, 0.2, -0.3, 0.4;
  bend_vector_state(qa, qda, qv, qdv);
  bend_angle_state(qv, qdv, qa2, qda2, &qa);
  EXPECT_LT((qa2.head<2>() - qa.head<2>()).norm(), 1e-14);
  EXPECT_LT((qda2.head<2>() - qda.head<2>()).norm(), 1e-14);
  EXPECT_EQ(qa2[2], 0.0);
  EXPECT_EQ(qa2[3], 1.2);                // the hinted plane
  EXPECT_NEAR(qda2[2], -0.3, 1e-15);     // thetadot survives at theta = 0
  bend_angle_state(qv, qdv, qa2, qda2);  // no hint: phi = 0 when straight
  EXPECT_EQ(qa2[3], 0.0);
}

// Reference S_m(z) and derivatives by direct summation in long double (no cancellation for
// z <= 10 at that precision); the model's series and closed forms must match it everywhere
// and meet at the threshold.
long double s_ref(int m, int deriv, long double z) {
  long double sum = 0.0L, fact = 1.0L;
  for (int j = 1; j <= m; ++j) fact *= j;
  for (int k = 0; k < 40; ++k) {
    if (k > 0) fact *= static_cast<long double>((2 * k + m - 1) * (2 * k + m));
    if (k < deriv) continue;
    long double c = 1.0L;
    for (int j = 0; j < deriv; ++j) c *= static_cast<long double>(k - j);
    sum += (k % 2 == 0 ? 1.0L : -1.0L) * c * std::pow(z, static_cast<long double>(k - deriv)) / fact;
  }
  return sum;
}

TEST(RotationSeries, MatchesTheDefiningSeriesAndMeetsAtTheThreshold) {
  for (double z : {0.0, 1e-12, 1e-6, 0.01, 0.3, 1.0, 2.5, 3.999, 4.0, 4.001, 6.0, 9.0, 10.0}) {
    const RotationSeries r = rotation_series(z);
    const double ref[8] = {static_cast<double>(s_ref(1, 0, z)), static_cast<double>(s_ref(2, 0, z)),
                           static_cast<double>(s_ref(3, 0, z)), static_cast<double>(s_ref(1, 1, z)),
                           static_cast<double>(s_ref(2, 1, z)), static_cast<double>(s_ref(3, 1, z)),
                           static_cast<double>(s_ref(1, 2, z)), static_cast<double>(s_ref(2, 2, z))};
    const double got[8] = {r.s1, r.s2, r.s3, r.d1, r.d2, r.d3, r.dd1, r.dd2};
    // Scale: the leading coefficient of each (1, 1/2, 1/6, 1/6, 1/24, 1/120, 1/60, 1/360).
    const double scale[8] = {1.0, 0.5, 1.0 / 6, 1.0 / 6, 1.0 / 24, 1.0 / 120, 1.0 / 60, 1.0 / 360};
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(got[k], ref[k], 2e-14 * scale[k]) << "z " << z << " entry " << k;
  }
  // The last series value and the first closed-form one (z one ulp apart) meet to ~1e-15.
  const RotationSeries a = rotation_series(std::nextafter(kRotationSeriesThreshold, 0.0));
  const RotationSeries b = rotation_series(kRotationSeriesThreshold);
  const double ga[8] = {a.s1, a.s2, a.s3, a.d1, a.d2, a.d3, a.dd1, a.dd2};
  const double gb[8] = {b.s1, b.s2, b.s3, b.d1, b.d2, b.d3, b.dd1, b.dd2};
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(ga[k], gb[k], 3e-15 * std::abs(gb[k])) << "entry " << k;
  const RotationSeries z0 = rotation_series(0.0);
  EXPECT_EQ(z0.s1, 1.0);
  EXPECT_EQ(z0.s2, 0.5);
  EXPECT_DOUBLE_EQ(z0.s3, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(z0.d1, -1.0 / 6.0);
  EXPECT_DOUBLE_EQ(z0.dd2, 1.0 / 360.0);
}

}  // namespace
