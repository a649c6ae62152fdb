// Properties every model must have, checked on every preset: the Lagrangian structure
// (M SPD, Mdot - 2C skew, C qdot from the Lagrangian), kinematics against finite
// differences, the regressor identity, parameter round trips and no heap in evaluation.
#include <gtest/gtest.h>

#include <random>

#include "model_test_util.hpp"
#include "teleop/testing/alloc_counter.hpp"

using namespace teleop::model;
using namespace teleop::model::test;

namespace {

class EveryPreset : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override { model = make_preset(GetParam()); }
  std::unique_ptr<Model> model;
  std::mt19937 rng{42};
};

constexpr int kSamples = 5;

TEST_P(EveryPreset, MassMatrixIsSymmetricPositiveDefinite) {
  const int n = model->dof();
  for (int k = 0; k < kSamples; ++k) {
    const auto e = evaluate(*model, random_q(GetParam(), n, rng), random_v(n, rng));
    EXPECT_LT((e.M - e.M.transpose()).norm(), 1e-12 * e.M.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(e.M);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0.0) << "sample " << k;
  }
}

TEST_P(EveryPreset, MdotMinusTwoCIsSkewSymmetric) {
  const int n = model->dof();
  for (int k = 0; k < kSamples; ++k) {
    const auto q = random_q(GetParam(), n, rng);
    const auto qd = random_v(n, rng);
    const double h = 1e-6;
    const auto ep = evaluate(*model, q + h * qd, qd), em = evaluate(*model, q - h * qd, qd);
    const auto e = evaluate(*model, q, qd);
    const Eigen::MatrixXd Mdot = (ep.M - em.M) / (2 * h);
    const Eigen::MatrixXd N = Mdot - 2 * e.C;
    EXPECT_LT((N + N.transpose()).norm(), 1e-6 * (1.0 + Mdot.norm() + e.C.norm())) << "sample " << k;
  }
}

// C qdot = Mdot qdot - 1/2 d/dq (qdot^T M qdot): pins C beyond skewness.
TEST_P(EveryPreset, CoriolisTermMatchesLagrangian) {
  const int n = model->dof();
  for (int k = 0; k < kSamples; ++k) {
    const auto q = random_q(GetParam(), n, rng);
    const auto qd = random_v(n, rng);
    const double h = 1e-6;
    const auto e = evaluate(*model, q, qd);
    const Eigen::MatrixXd Mdot = (evaluate(*model, q + h * qd, qd).M - evaluate(*model, q - h * qd, qd).M) / (2 * h);
    Eigen::VectorXd dT(n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
      dq[i] = h;
      const double tp = qd.dot(evaluate(*model, q + dq, qd).M * qd);
      const double tm = qd.dot(evaluate(*model, q - dq, qd).M * qd);
      dT[i] = 0.5 * (tp - tm) / (2 * h);
    }
    const Eigen::VectorXd expect = Mdot * qd - dT;
    EXPECT_LT((e.C * qd - expect).norm(), 1e-6 * (1.0 + expect.norm())) << "sample " << k;
  }
}

// Christoffel symbols are symmetric in their lower indices: C(q, x) y = C(q, y) x. With the
// Lagrangian C qdot above this singles out the Christoffel C among all valid factorisations.
TEST_P(EveryPreset, CoriolisMatrixIsTheChristoffelForm) {
  const int n = model->dof();
  const auto q = random_q(GetParam(), n, rng);
  const auto x = random_v(n, rng), y = random_v(n, rng);
  const Eigen::VectorXd cxy = evaluate(*model, q, x).C * y, cyx = evaluate(*model, q, y).C * x;
  EXPECT_LT((cxy - cyx).norm(), 1e-12 * (1.0 + cxy.norm()));
}

TEST_P(EveryPreset, JacobianMatchesFiniteDifference) {
  const int n = model->dof();
  for (int k = 0; k < kSamples; ++k) {
    const auto q = random_q(GetParam(), n, rng);
    const auto e = evaluate(*model, q, random_v(n, rng));
    const double h = 1e-6;
    Eigen::MatrixXd fd(model->task_dim(), n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
      dq[i] = h;
      fd.col(i) = (evaluate(*model, q + dq, q).h - evaluate(*model, q - dq, q).h) / (2 * h);
    }
    EXPECT_LT((fd - e.J).norm(), 1e-7 * (1.0 + e.J.norm())) << "sample " << k;
  }
}

TEST_P(EveryPreset, JacobianDerivativeMatchesFiniteDifference) {
  const int n = model->dof();
  for (int k = 0; k < kSamples; ++k) {
    const auto q = random_q(GetParam(), n, rng);
    const auto qd = random_v(n, rng);
    const auto e = evaluate(*model, q, qd);
    const double h = 1e-6;
    const Eigen::MatrixXd fd = (evaluate(*model, q + h * qd, qd).J - evaluate(*model, q - h * qd, qd).J) / (2 * h);
    EXPECT_LT((fd - e.Jdot).norm(), 1e-7 * (1.0 + e.Jdot.norm())) << "sample " << k;
  }
}

// G is the gradient of a potential: its Jacobian is symmetric.
TEST_P(EveryPreset, GravityIsAGradient) {
  const int n = model->dof();
  const auto q = random_q(GetParam(), n, rng);
  const double h = 1e-6;
  Eigen::MatrixXd dG(n, n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(n);
    dq[i] = h;
    dG.col(i) = (evaluate(*model, q + dq, q).G - evaluate(*model, q - dq, q).G) / (2 * h);
  }
  EXPECT_LT((dG - dG.transpose()).norm(), 1e-6 * (1.0 + dG.norm()));
}

TEST_P(EveryPreset, PotentialGradientIsGravityPlusElasticTorque) {
  const int n = model->dof();
  const auto q = random_q(GetParam(), n, rng);
  const auto e = evaluate(*model, q, q);
  const double h = 1e-6;
  Eigen::VectorXd grad(n);
  for (int i = 0; i < n; ++i) {
    VecQ qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    grad[i] = (model->potential_energy(qp) - model->potential_energy(qm)) / (2 * h);
  }
  const Eigen::VectorXd expect = e.G + e.Kq;
  EXPECT_LT((grad - expect).norm(), 1e-7 * (1.0 + expect.norm()));
}

TEST_P(EveryPreset, RegressorReproducesDynamicsExactly) {
  const int n = model->dof();
  for (int k = 0; k < kSamples; ++k) {
    const auto q = random_q(GetParam(), n, rng);
    const auto qd = random_v(n, rng), v = random_v(n, rng), a = random_v(n, rng);
    const auto e = evaluate(*model, q, qd, &v, &a);
    const Eigen::VectorXd theta = model->params();
    ASSERT_EQ(e.Y.cols(), model->num_params());
    const Eigen::VectorXd rhs = e.M * a + (e.C + e.B) * v + e.Kq + e.G;
    EXPECT_LT((e.Y * theta - rhs).norm(), 1e-12 * (1.0 + rhs.norm())) << "sample " << k;
  }
}

// The regressor is linear in Theta: the model rebuilt with other parameters agrees with Y.
TEST_P(EveryPreset, RegressorPredictsOtherParameters) {
  const int n = model->dof();
  const auto q = random_q(GetParam(), n, rng);
  const auto qd = random_v(n, rng), v = random_v(n, rng), a = random_v(n, rng);
  const auto e = evaluate(*model, q, qd, &v, &a);
  VecP theta2 = model->params();
  for (int j = 0; j < theta2.size(); ++j) theta2[j] *= 1.0 + 0.1 * (j + 1);
  const auto other = model->with_params(theta2);
  const auto e2 = evaluate(*other, q, qd, &v, &a);
  const Eigen::VectorXd rhs = e2.M * a + (e2.C + e2.B) * v + e2.Kq + e2.G;
  EXPECT_LT((e.Y * Eigen::VectorXd(theta2) - rhs).norm(), 1e-10 * (1.0 + rhs.norm()));
}

TEST_P(EveryPreset, WithParamsRoundTrips) {
  const int n = model->dof();
  const auto q = random_q(GetParam(), n, rng);
  const auto qd = random_v(n, rng);
  const auto same = model->with_params(model->params());
  EXPECT_EQ(same->name(), model->name());
  EXPECT_EQ(same->param_names().size(), model->param_names().size());
  const auto e1 = evaluate(*model, q, qd), e2 = evaluate(*same, q, qd);
  EXPECT_LT((e1.M - e2.M).norm(), 1e-14 * e1.M.norm());
  EXPECT_LT((e1.G - e2.G).norm(), 1e-14 * (1.0 + e1.G.norm()));
  VecP theta2 = model->params();
  for (int j = 0; j < theta2.size(); ++j) theta2[j] = 0.5 + 0.25 * j;
  EXPECT_LT((model->with_params(theta2)->params() - theta2).norm(), 1e-15);
  EXPECT_THROW((void)model->with_params(VecP::Zero(theta2.size() + 1)), std::invalid_argument);
}

TEST_P(EveryPreset, BodyPointAtEndOfLastBodyIsTheTip) {
  const int n = model->dof();
  const auto q = random_q(GetParam(), n, rng);
  const auto e = evaluate(*model, q, q);
  VecX p;
  MatXQ jp;
  model->body_point(VecQ(q), model->num_bodies() - 1, 1.0, p, jp);
  EXPECT_LT((Eigen::VectorXd(p) - e.h).norm(), 1e-12);
  EXPECT_LT((Eigen::MatrixXd(jp) - e.J).norm(), 1e-10 * (1.0 + e.J.norm()));
}

TEST_P(EveryPreset, BodyPointJacobianMatchesFiniteDifference) {
  const int n = model->dof();
  const auto q = random_q(GetParam(), n, rng);
  const double h = 1e-6;
  for (int body = 0; body < model->num_bodies(); ++body) {
    for (double s : {0.0, 0.37, 1.0}) {
      VecX p;
      MatXQ jp;
      model->body_point(VecQ(q), body, s, p, jp);
      Eigen::MatrixXd fd(model->task_dim(), n);
      for (int i = 0; i < n; ++i) {
        VecQ qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        VecX pp, pm;
        MatXQ dummy;
        model->body_point(qp, body, s, pp, dummy);
        model->body_point(qm, body, s, pm, dummy);
        fd.col(i) = (pp - pm) / (2 * h);
      }
      EXPECT_LT((fd - Eigen::MatrixXd(jp)).norm(), 1e-7 * (1.0 + fd.norm())) << "body " << body << " s " << s;
    }
  }
}

TEST_P(EveryPreset, BodyPointRateIsTheDerivativeOfTheJacobian) {
  const int n = model->dof();
  const VecQ q = random_q(GetParam(), n, rng), qd = random_v(n, rng);
  const double h = 1e-6;
  for (int body = 0; body < model->num_bodies(); ++body) {
    for (double s : {0.0, 0.61, 1.0}) {
      VecX p, p0;
      MatXQ jp, jp0, jpd, jpp, jpm;
      model->body_point_rate(q, qd, body, s, p, jp, jpd);
      model->body_point(q, body, s, p0, jp0);
      EXPECT_LT((p - p0).norm(), 1e-14);
      EXPECT_LT((jp - jp0).norm(), 1e-14);
      model->body_point(q + h * qd, body, s, p0, jpp);
      model->body_point(q - h * qd, body, s, p0, jpm);
      const MatXQ fd = (jpp - jpm) / (2 * h);
      EXPECT_LT((fd - jpd).norm(), 1e-7 * (1.0 + fd.norm())) << "body " << body << " s " << s;
      // The interface's numerical default agrees with the exact override.
      MatXQ jpd_default;
      model->Model::body_point_rate(q, qd, body, s, p0, jp0, jpd_default);
      EXPECT_LT((jpd_default - jpd).norm(), 1e-6 * (1.0 + fd.norm()));
    }
  }
}

TEST_P(EveryPreset, CheckSizesNamesTheWrongArgument) {
  const int n = model->dof();
  EXPECT_EQ(check_sizes(*model, n, n), "");
  EXPECT_EQ(check_sizes(*model, n + 1, n),
            "wrong argument size for q: expected " + std::to_string(n) + ", got " + std::to_string(n + 1));
  EXPECT_NE(check_sizes(*model, n, 0).find("qdot"), std::string::npos);
}

TEST_P(EveryPreset, EvaluationAllocatesNothing) {
  const int n = model->dof();
  Data d = model->make_data();
  const VecQ q = random_q(GetParam(), n, rng), qd = random_v(n, rng), v = random_v(n, rng), a = random_v(n, rng);
  VecX p;
  MatXQ jp, jpd;
  teleop::testing::AllocationScope scope;
  for (int k = 0; k < 3; ++k) {
    model->compute_kinematics(d, q, qd);
    model->compute_dynamics(d, q, qd);
    model->compute_regressor(d, q, qd, v, a);
    model->body_point(q, model->num_bodies() - 1, 0.5, p, jp);
    model->body_point_rate(q, qd, model->num_bodies() - 1, 0.5, p, jp, jpd);
    model->Model::body_point_rate(q, qd, 0, 0.5, p, jp, jpd);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(d.M.allFinite());
}

// Unforced, with K, B and gravity left out: T = 1/2 qdot^T M qdot is conserved.
TEST_P(EveryPreset, KineticEnergyConservedUnderRk4) {
  const int n = model->dof();
  Data d = model->make_data();
  auto accel = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    model->compute_dynamics(d, VecQ(q), VecQ(qd));
    const Eigen::MatrixXd M = d.M;
    const Eigen::VectorXd rhs = -(Eigen::MatrixXd(d.C) * qd);
    return Eigen::VectorXd(M.ldlt().solve(rhs));
  };
  auto energy = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
    model->compute_dynamics(d, VecQ(q), VecQ(qd));
    return 0.5 * qd.dot(Eigen::MatrixXd(d.M) * qd);
  };
  Eigen::VectorXd q = random_q(GetParam(), n, rng), qd = 0.5 * random_v(n, rng);
  if (is_spatial_pcc(GetParam())) {
    for (int i = 0; i < n; i += 2) q[i] = 0.8 + 0.1 * i;  // keep the phi inertia well away from 0
  }
  const double e0 = energy(q, qd);
  const double dt = 1e-3;
  for (int k = 0; k < 2000; ++k) {
    const auto k1v = accel(q, qd);
    const Eigen::VectorXd k1q = qd;
    const Eigen::VectorXd k2q = qd + 0.5 * dt * k1v;
    const auto k2v = accel(q + 0.5 * dt * k1q, k2q);
    const Eigen::VectorXd k3q = qd + 0.5 * dt * k2v;
    const auto k3v = accel(q + 0.5 * dt * k2q, k3q);
    const Eigen::VectorXd k4q = qd + dt * k3v;
    const auto k4v = accel(q + dt * k3q, k4q);
    q += dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
    qd += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  EXPECT_LT(std::abs(energy(q, qd) - e0) / e0, 1e-6);
}

// The same robots under gravity (the planar presets are horizontal): G is the gradient of
// potential_energy and T + P is conserved without damping.
std::vector<std::shared_ptr<Model>> gravity_models() {
  std::vector<std::shared_ptr<Model>> v;
  v.push_back(make_preset("spatial2_sim"));
  v.push_back(make_preset("spatial2_sim_cv"));
  v.push_back(make_preset("elbow3_sim"));
  auto pp = planar3_sim_params();
  pp.gravity = Eigen::Vector2d(1.0, -9.81);
  v.push_back(std::make_shared<PlanarPcc>("planar_g", pp));
  auto ap = augmented3_sim_params();
  ap.gravity = Eigen::Vector2d(0.0, -9.81);
  v.push_back(std::make_shared<Augmented>("augmented_g", ap));
  auto fp = fem3_sim_params();
  fp.gravity = Eigen::Vector2d(0.0, -9.81);
  v.push_back(std::make_shared<FemPlant>("fem_g", fp));
  return v;
}

TEST(UnderGravity, GravityTorqueIsThePotentialGradient) {
  std::mt19937 rng(5);
  for (const auto& m : gravity_models()) {
    const int n = m->dof();
    const auto q = random_q(std::string(m->name()), n, rng);
    const auto e = evaluate(*m, q, q);
    ASSERT_GT(e.G.norm(), 0.1) << m->name();
    const double h = 1e-6;
    Eigen::VectorXd grad(n);
    for (int i = 0; i < n; ++i) {
      VecQ qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      grad[i] = (m->potential_energy(qp) - m->potential_energy(qm)) / (2 * h);
    }
    EXPECT_LT((grad - e.G - e.Kq).norm(), 1e-7 * (1.0 + e.G.norm())) << m->name();
  }
}

// Fast swings under gravity need small RK4 steps; a model inconsistency (G not the
// gradient of P, a wrong C) would leave a drift floor that does not shrink with the step,
// so the test asks for either a tiny drift or fourth-order convergence.
TEST(UnderGravity, TotalEnergyConservedWithoutDamping) {
  std::mt19937 rng(9);
  for (const auto& m : gravity_models()) {
    const int n = m->dof();
    Data d = m->make_data();
    auto accel = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
      m->compute_dynamics(d, VecQ(q), VecQ(qd));
      const Eigen::VectorXd rhs = -(Eigen::MatrixXd(d.C) * qd) - Eigen::VectorXd(d.G) - Eigen::VectorXd(d.Kq);
      return Eigen::VectorXd(Eigen::MatrixXd(d.M).ldlt().solve(rhs));
    };
    auto kinetic = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
      m->compute_dynamics(d, VecQ(q), VecQ(qd));
      return 0.5 * qd.dot(Eigen::MatrixXd(d.M) * qd);
    };
    Eigen::VectorXd q0 = random_q(std::string(m->name()), n, rng), qd0 = 0.3 * random_v(n, rng);
    if (m->name() == "spatial2_sim") q0 << 0.9, 0.3, 1.1, -0.4;
    auto drift = [&](double dt) {
      Eigen::VectorXd q = q0, qd = qd0;
      const double e0 = kinetic(q, qd) + m->potential_energy(VecQ(q));
      double swing = 0.0;
      for (int k = 0; k < static_cast<int>(std::lround(1.0 / dt)); ++k) {
        const auto k1v = accel(q, qd);
        const Eigen::VectorXd k1q = qd;
        const Eigen::VectorXd k2q = qd + 0.5 * dt * k1v;
        const auto k2v = accel(q + 0.5 * dt * k1q, k2q);
        const Eigen::VectorXd k3q = qd + 0.5 * dt * k2v;
        const auto k3v = accel(q + 0.5 * dt * k2q, k3q);
        const Eigen::VectorXd k4q = qd + dt * k3v;
        const auto k4v = accel(q + dt * k3q, k4q);
        q += dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q);
        qd += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
        swing = std::max(swing, kinetic(q, qd));
      }
      EXPECT_GT(swing, 1e-3) << m->name();  // the robot did move
      return std::abs(kinetic(q, qd) + m->potential_energy(VecQ(q)) - e0) / swing;
    };
    const double coarse = drift(5e-4), fine = drift(2.5e-4);
    EXPECT_TRUE(fine < 1e-6 || fine < coarse / 8.0) << m->name() << ": drift " << coarse << " -> " << fine;
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, EveryPreset, ::testing::ValuesIn(list_presets()),
                         [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

TEST(Presets, UnknownNameIsRejectedWithTheKnownNames) {
  try {
    (void)make_preset("nope");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spatial2_sim"), std::string::npos);
  }
}

TEST(Presets, NominalThetaHasTheModelsLength) {
  for (const auto& name : list_presets()) {
    const auto nominal = preset_nominal_theta(name);
    if (nominal) {
      EXPECT_EQ(nominal->size(), make_preset(name)->num_params()) << name;
    }
  }
}

}  // namespace
