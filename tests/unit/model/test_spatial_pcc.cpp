// The spatial PCC model (4.2) against its definition: M from the triple integral over
// (s, d, b) of rho grad P^T grad P with P written as in the text (H matrices), the
// continuity of the theta -> 0 series, quadrature convergence and the K, B errata.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "model_test_util.hpp"
#include "teleop/model/quadrature.hpp"
#include "teleop/model/series.hpp"

using namespace teleop::model;
using namespace teleop::model::test;
using std::numbers::pi;

namespace {

Eigen::Matrix4d h_segment(double th, double ph, double s, double L) {
  const double a = th * s;
  // Numerical integrals of sin/cos(theta u) would hide nothing here; use the closed form
  // away from 0 only (the tests call this with |theta| >= 0.2).
  const double is = L * (1.0 - std::cos(a)) / th, ic = L * std::sin(a) / th;
  Eigen::Matrix4d H = Eigen::Matrix4d::Identity();
  H.topLeftCorner<3, 3>() =
      (Eigen::AngleAxisd(ph, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(-ph, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  H.topRightCorner<3, 1>() << std::cos(ph) * is, std::sin(ph) * is, ic;
  return H;
}

// P^i_{s,d,b} = T_base H_1 ... H_s^i [ (d D/2) cos b, (d D/2) sin b, 0, 1 ] (4.2.1 erratum).
Eigen::Vector3d point(const SpatialPccParams& p, const Eigen::VectorXd& q, int i, double s, double d, double b) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(p.phi_base, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(p.alpha_base, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  T.topRightCorner<3, 1>() = p.base_position;
  for (int k = 0; k < i; ++k) T = T * h_segment(q[2 * k], q[2 * k + 1], 1.0, p.segments[k].length);
  T = T * h_segment(q[2 * i], q[2 * i + 1], s, p.segments[i].length);
  const double r = d * p.segments[i].diameter / 2.0;
  return (T * Eigen::Vector4d(r * std::cos(b), r * std::sin(b), 0.0, 1.0)).head<3>();
}

}  // namespace

TEST(SpatialPcc, InertiaMatchesTheTripleIntegralDefinition) {
  auto p = spatial2_sim_params();
  p.segments[1].diameter = 0.3;  // make the cross-section term visible
  p.segments[1].mass = 1.7;
  const SpatialPcc model("s", p);
  Eigen::VectorXd q(4);
  q << 0.7, -0.4, 1.3, 2.1;
  const int n = 4;
  const auto gs = gauss_legendre_01(16);
  const auto gd = gauss_legendre_01(4);
  const int nb = 8;  // uniform rule, exact for the cos^2 b, sin^2 b terms
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd G = Eigen::VectorXd::Zero(n);
  const double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    for (std::size_t ks = 0; ks < gs.nodes.size(); ++ks) {
      for (std::size_t kd = 0; kd < gd.nodes.size(); ++kd) {
        for (int kb = 0; kb < nb; ++kb) {
          const double s = gs.nodes[ks], d = gd.nodes[kd], b = 2 * pi * kb / nb;
          // rho = m d / pi (SEED_NOTES mass density), measure ds dd db.
          const double w = gs.weights[ks] * gd.weights[kd] * (2 * pi / nb) * p.segments[i].mass * d / pi;
          Eigen::MatrixXd Jp(3, n);
          for (int a = 0; a < n; ++a) {
            Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
            dq[a] = h;
            Jp.col(a) = (point(p, q + dq, i, s, d, b) - point(p, q - dq, i, s, d, b)) / (2 * h);
          }
          M += w * Jp.transpose() * Jp;
          G -= w * Jp.transpose() * p.gravity;
        }
      }
    }
  }
  const auto e = evaluate(model, q, q);
  EXPECT_LT((e.M - M).norm(), 1e-7 * M.norm());
  EXPECT_LT((e.G - G).norm(), 1e-7 * G.norm());
  EXPECT_LT((e.h - point(p, q, 1, 1.0, 0.0, 0.0)).norm(), 1e-14);
}

TEST(SpatialPcc, StraightRobotLiesAlongBaseZ) {
  const auto model = make_preset("spatial2_sim");  // base pointing down
  const auto e = evaluate(*model, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4));
  EXPECT_LT((e.h - Eigen::Vector3d(0, 0, -2)).norm(), 1e-14);
}

TEST(SpatialPcc, ContinuousAtZeroBend) {
  const auto model = make_preset("spatial2_sim");
  Eigen::VectorXd q0(4), q1(4), qd(4);
  q0 << 0.0, 0.3, 0.0, -0.7;
  q1 << 1e-8, 0.3, -1e-8, -0.7;
  qd << 0.4, -0.2, 0.9, 0.5;
  const auto a = evaluate(*model, q0, qd), b = evaluate(*model, q1, qd);
  for (const auto* m : {&a.M, &a.C, &a.J, &a.Jdot}) ASSERT_TRUE(m->allFinite());
  EXPECT_LT((a.M - b.M).norm(), 1e-7);
  EXPECT_LT((a.C - b.C).norm(), 1e-7);
  EXPECT_LT((a.G - b.G).norm(), 1e-6);
  EXPECT_LT((a.h - b.h).norm(), 1e-7);
  EXPECT_LT((a.J - b.J).norm(), 1e-7);
  EXPECT_LT((a.Jdot - b.Jdot).norm(), 1e-7);
}

TEST(ArcFunctions, SeriesMeetsClosedFormAtTheThreshold) {
  const double eps = 1e-15;  // derivative effects stay below 1e-14
  for (double x0 : {kArcSeriesThreshold, -kArcSeriesThreshold}) {
    const auto a = arc_functions(x0 - eps), b = arc_functions(x0 + eps);
    EXPECT_NEAR(a.F, b.F, 1e-13);
    EXPECT_NEAR(a.dF, b.dF, 1e-13);
    EXPECT_NEAR(a.ddF, b.ddF, 1e-12);
    EXPECT_NEAR(a.G, b.G, 1e-13);
    EXPECT_NEAR(a.dG, b.dG, 1e-13);
    EXPECT_NEAR(a.ddG, b.ddG, 1e-12);
  }
  const auto z = arc_functions(0.0);
  EXPECT_EQ(z.F, 0.0);
  EXPECT_EQ(z.G, 1.0);
  EXPECT_DOUBLE_EQ(z.dF, 0.5);
  EXPECT_DOUBLE_EQ(z.ddG, -1.0 / 3.0);
}

TEST(SpatialPcc, StiffnessAndDampingFollowTheErratum) {
  const auto model = make_preset("spatial2_sim");  // k 0.4, beta 0.25
  Eigen::VectorXd q(4), qd = Eigen::VectorXd::Zero(4);
  q << 0.5, -0.5, 0.25, 0.5;
  const auto e = evaluate(*model, q, qd);
  Eigen::VectorXd kq(4);
  kq << 0.4 * 0.5, 0.0, 0.4 * 0.25, 0.0;  // K_i = diag(k, 0)
  EXPECT_LT((e.Kq - kq).norm(), 1e-15);
  Eigen::VectorXd bd(4);
  bd << 0.25, 0.25 * 0.25, 0.25, 0.25 * 0.0625;  // B_i = beta diag(1, theta^2)
  EXPECT_LT((e.B.diagonal() - bd).norm(), 1e-15);
}

TEST(SpatialPcc, DefaultQuadratureIsConverged) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-pi, pi);
  auto p = spatial2_sim_params();
  const SpatialPcc coarse("c", p);
  p.quadrature_order = 40;
  const SpatialPcc fine("f", p);
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd q(4);
    for (int i = 0; i < 4; ++i) q[i] = u(rng);
    const auto a = evaluate(coarse, q, q), b = evaluate(fine, q, q);
    EXPECT_LT((a.M - b.M).norm(), 1e-9 * b.M.norm());
  }
}

TEST(SpatialPcc, PerSegmentElasticThetaHasThreeEntriesPerSegment) {
  auto p = spatial2_sim_params();
  p.shared_elastic = false;
  const SpatialPcc m("s", p);
  ASSERT_EQ(m.num_params(), 6);
  EXPECT_EQ(m.param_names()[2], "k_1");
  EXPECT_EQ(m.param_names()[5], "beta_2");
  p.shared_elastic = true;
  p.segments[1].stiffness = 0.9;
  EXPECT_THROW(SpatialPcc("bad", p), std::invalid_argument);
}
