// The planar soft models: the distributed-mass model (3.2) against its printed definition,
// the augmented RPPR map (2.2), the FEM plant's equivalent stiffness and damping (2.5.1),
// continuity at zero curvature and quadrature convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "model_test_util.hpp"
#include "teleop/model/quadrature.hpp"

using namespace teleop::model;
using namespace teleop::model::test;
using std::numbers::pi;

namespace {

// Numerical L int_0^s (sin, cos)(beta + q u) du: independent of the closed forms and series.
Eigen::Vector2d arc(double L, double beta, double q, double s) {
  const auto g = gauss_legendre_01(20);
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < g.nodes.size(); ++k) {
    const double a = beta + q * s * g.nodes[k];
    r += g.weights[k] * s * L * Eigen::Vector2d(std::sin(a), std::cos(a));
  }
  return r;
}

// (3.2.1) with the perpendicular lateral offset (SEED_NOTES erratum): (-dD cos a, +dD sin a).
Eigen::Vector2d point(const PlanarPccParams& p, const Eigen::VectorXd& q, int i, double s, double d) {
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  double beta = 0.0;
  for (int k = 0; k < i; ++k) {
    x += arc(p.segments[k].length, beta, q[k], 1.0);
    beta += q[k];
  }
  x += arc(p.segments[i].length, beta, q[i], s);
  const double a = beta + q[i] * s;
  const double D = p.segments[i].diameter;
  return x + Eigen::Vector2d(-d * D * std::cos(a), d * D * std::sin(a));
}

}  // namespace

TEST(PlanarPcc, InertiaAndGravityMatchTheDefinition) {
  auto p = planar3_sim_params();
  p.segments[1].diameter = 0.4;
  p.segments[2].mass = 2.0;
  p.gravity = Eigen::Vector2d(3.0, -9.81);
  const PlanarPcc model("p", p);
  Eigen::VectorXd q(3);
  q << 0.9, -1.4, 2.2;
  const int n = 3;
  const auto gs = gauss_legendre_01(16), gd = gauss_legendre_01(3);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd G = Eigen::VectorXd::Zero(n);
  const double h = 1e-6;
  for (int i = 0; i < n; ++i) {
    for (std::size_t ks = 0; ks < gs.nodes.size(); ++ks) {
      for (std::size_t kd = 0; kd < gd.nodes.size(); ++kd) {
        const double s = gs.nodes[ks], d = gd.nodes[kd] - 0.5;
        const double w = gs.weights[ks] * gd.weights[kd] * p.segments[i].mass;  // rho_i = m_i
        Eigen::MatrixXd J(2, n);
        for (int a = 0; a < n; ++a) {
          Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
          dq[a] = h;
          J.col(a) = (point(p, q + dq, i, s, d) - point(p, q - dq, i, s, d)) / (2 * h);
        }
        M += w * J.transpose() * J;
        G -= w * J.transpose() * p.gravity;
      }
    }
  }
  const auto e = evaluate(model, q, q);
  EXPECT_LT((e.M - M).norm(), 1e-7 * M.norm());
  EXPECT_LT((e.G - G).norm(), 1e-7 * G.norm());
  EXPECT_LT((e.h - point(p, q, 2, 1.0, 0.0)).norm(), 1e-13);
}

TEST(PlanarPcc, StraightRobotLiesAlongPlusY) {
  const auto model = make_preset("planar3_exp");
  const auto e = evaluate(*model, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3));
  EXPECT_LT((e.h - Eigen::Vector2d(0.0, 0.375)).norm(), 1e-15);
  Eigen::VectorXd q(3);
  q << 0.3, 0.0, 0.0;  // positive curvature bends towards +x
  EXPECT_GT(evaluate(*model, q, q).h.x(), 0.0);
}

TEST(PlanarPcc, ContinuousAtZeroCurvature) {
  for (const char* name : {"planar3_sim", "augmented3_sim"}) {
    const auto model = make_preset(name);
    Eigen::VectorXd q0(3), q1(3), qd(3);
    q0 << 0.0, 0.5, 0.0;
    q1 << 1e-8, 0.5, -1e-8;
    qd << 0.3, -0.6, 0.8;
    const auto a = evaluate(*model, q0, qd), b = evaluate(*model, q1, qd);
    ASSERT_TRUE(a.M.allFinite() && a.C.allFinite() && a.Jdot.allFinite()) << name;
    EXPECT_LT((a.M - b.M).norm(), 1e-7) << name;
    EXPECT_LT((a.C - b.C).norm(), 1e-7) << name;
    EXPECT_LT((a.J - b.J).norm(), 1e-7) << name;
    EXPECT_LT((a.Jdot - b.Jdot).norm(), 1e-7) << name;
  }
}

TEST(PlanarPcc, DefaultQuadratureIsConvergedForEveryPlanarPreset) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-pi, pi);
  for (const auto& params : {planar3_sim_params(), planar3_exp_params()}) {
    auto fine_p = params;
    fine_p.quadrature_order = 40;
    const PlanarPcc coarse("c", params), fine("f", fine_p);
    for (int k = 0; k < 20; ++k) {
      Eigen::VectorXd q(3);
      for (int i = 0; i < 3; ++i) q[i] = u(rng);
      const auto a = evaluate(coarse, q, q), b = evaluate(fine, q, q);
      EXPECT_LT((a.M - b.M).norm(), 1e-9 * b.M.norm());
    }
  }
}

TEST(Augmented, RpprChainReachesThePccTip) {
  const auto aug = make_preset("augmented3_sim");
  const auto& model = dynamic_cast<const Augmented&>(*aug);
  Eigen::VectorXd q(3);
  q << 0.8, -0.3, 1.7;
  const Eigen::VectorXd xi = model.augmented_configuration(q);
  // R(xi_1) P(xi_2) P(xi_3) R(xi_4) per segment, angles from +y towards +x.
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  double ang = 0.0;
  for (int i = 0; i < 3; ++i) {
    ang += xi[4 * i];
    x += (xi[4 * i + 1] + xi[4 * i + 2]) * Eigen::Vector2d(std::sin(ang), std::cos(ang));
    ang += xi[4 * i + 3];
  }
  EXPECT_LT((x - evaluate(model, q, q).h).norm(), 1e-14);
  EXPECT_NEAR(xi[1], std::sin(0.4) / 0.8, 1e-15);  // L sin(q/2)/q with L = 1
}

TEST(Augmented, LumpedMassesGiveTheTextbookInertiaWhenStraight) {
  // Straight single segment: chord centre at L/2, tip at L, both swing about the base.
  AugmentedParams p = augmented3_sim_params();
  p.segments.resize(1);
  const Augmented model("a", p);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
  // d(centre)/dq at q = 0 is L/4 (half of the tip's L/2), so M = m (L/4)^2 + m_e (L/2)^2.
  EXPECT_NEAR(evaluate(model, q, q).M(0, 0), 1.0 / 16.0 + 0.05 / 4.0, 1e-14);
}

TEST(FemPlant, EquivalentSegmentStiffnessAndDampingAreSixSpringsInSeries) {
  const auto fem = make_preset("fem3_sim");
  const auto& plant = dynamic_cast<const FemPlant&>(*fem);
  EXPECT_DOUBLE_EQ(plant.equivalent_segment_stiffness(), 0.5);
  EXPECT_DOUBLE_EQ(plant.equivalent_segment_damping(), 0.2);
  // From the plant's own K and B and the transmission matrix: (A^T K^-1 A)^-1.
  const Eigen::MatrixXd A = plant.transmission_matrix();
  ASSERT_EQ(A.rows(), 18);
  ASSERT_EQ(A.cols(), 3);
  Eigen::VectorXd q = Eigen::VectorXd::Ones(18), qd = Eigen::VectorXd::Ones(18);
  const auto e = evaluate(plant, q, qd);
  const Eigen::VectorXd kdiag = e.Kq.cwiseQuotient(q);
  const Eigen::MatrixXd keq = (A.transpose() * kdiag.cwiseInverse().asDiagonal() * A).inverse();
  const Eigen::MatrixXd deq = (A.transpose() * e.B.diagonal().cwiseInverse().asDiagonal() * A).inverse();
  EXPECT_LT((keq - 0.5 * Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-14);
  EXPECT_LT((deq - 0.2 * Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-14);
}

TEST(FemPlant, StaticSegmentTorqueBendsLikeTheEquivalentSpring) {
  const auto fem = make_preset("fem3_sim");
  const auto& plant = dynamic_cast<const FemPlant&>(*fem);
  VecQ tau_s(3), tau_sim, q_s;
  tau_s << 0.2, -0.1, 0.05;
  plant.to_joint_torques(tau_s, tau_sim);
  const VecQ q_sim = tau_sim / plant.parameters().joint_stiffness;  // K q_sim = A tau_s, no gravity
  plant.to_curvatures(q_sim, q_s);
  EXPECT_LT((q_s - tau_s / 0.5).norm(), 1e-15);
}

TEST(FemPlant, ConvergesToThePccArcWithMoreLinks) {
  auto err = [](int links) {
    FemPlantParams p = fem3_sim_params();
    p.links_per_segment = links;
    const FemPlant plant("f", p);
    VecQ qs(3), qsim;
    qs << 0.9, -0.6, 1.2;
    plant.from_curvatures(qs, qsim);
    const auto pcc = make_preset("planar3_sim");
    const Eigen::VectorXd q(qs);
    return (evaluate(plant, Eigen::VectorXd(qsim), Eigen::VectorXd(qsim)).h - evaluate(*pcc, q, q).h).norm();
  };
  const double e6 = err(6), e12 = err(12);
  EXPECT_LT(e6, 0.15);
  EXPECT_LT(e12, 0.6 * e6);  // first order in 1/N: joints at the proximal link ends
}
